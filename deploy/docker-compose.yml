# The stack's services: one list, used by docker-compose (containers, see deploy/Dockerfile) and by
# the native launcher (build/bin/datethin-launch), which reads this same file.
#
# Every service uses the host network and the loopback DDS config, so the containers and the
# native processes talk the same way. `command` starts with the program name; the launcher finds
# it in build/bin, the image in /opt/datethin/bin (on PATH).
#
# Scale-out (the launcher's --scale, docs/services.md): a service with `x-replica-args` may run N
# times; replica K of N gets these arguments ({k}, {n} replaced) after its command. The stages own
# a partition of the task ids each; planner K addresses arm K, so the two scale together
# (`x-scale-with`).
#
# Faults: `x-restart-args` are appended when the launcher restarts a service ({first_start_wall_ns}
# replaced), and an exit code in `x-final-exit-codes` is not restarted (docs/services.md).
#
# The containers test (tests/containers/run_compose_chain.sh) runs this file with the runtime
# image; docs/deployment.md.
version: "3.7"

x-datethin: &datethin
  image: localhost/datethin:latest
  build:
    context: ..
    dockerfile: deploy/Dockerfile
    network: host
  network_mode: host
  environment:
    CYCLONEDDS_URI: file:///opt/datethin/deploy/cyclonedds-loopback.xml

services:
  recorder:
    <<: *datethin
    command: ["recorder", "record", "--out", "/tmp/datethin-recording.db"]
    restart: on-failure

  sensor-fusion:
    <<: *datethin
    command: ["sensor-fusion"]
    restart: on-failure
    x-replica-args: ["--instance", "sensor-fusion-{k}", "--partition", "{k}/{n}"]

  meta-mapper:
    <<: *datethin
    command: ["meta-mapper"]
    restart: on-failure
    x-replica-args: ["--instance", "meta-mapper-{k}", "--partition", "{k}/{n}"]

  tdmp-planner:
    <<: *datethin
    command: ["tdmp-planner"]
    restart: on-failure
    x-replica-args: ["--instance", "tdmp-planner-{k}", "--partition", "{k}/{n}", "--set", "arm_id=arm-{k}"]
    x-scale-with: arm-sim

  arm-sim:
    <<: *datethin
    command: ["arm-sim", "--instance", "arm-1"]
    restart: on-failure
    x-replica-args: ["--instance", "arm-{k}"]

  bunch-generator:
    <<: *datethin
    command: ["bunch-generator", "--count", "200", "--mix", "--seed", "1"]
    restart: on-failure
    # The native launcher resumes a restarted generator's batch (docs/services.md, Faults and
    # restarts); 1 (a bunch could not be built), 2 (usage) and 3 (outcomes missing) are answers.
    x-restart-args: ["--resume-since", "{first_start_wall_ns}"]
    x-final-exit-codes: [1, 2, 3]

  # The live view (profile "live": started only when asked for, scripts/run.sh --live PORT or the
  # launcher's --profile live): Foxglove WebSocket bridge and the live page on one port,
  # http://127.0.0.1:8765/ (docs/live.md). Read-only; bridge-publisher (profile live-publish) lets
  # clients send SafetyStop and TaskCancel.
  bridge:
    <<: *datethin
    command: ["datethin-bridge"]
    restart: on-failure
    profiles: ["live"]

  bridge-publisher:
    <<: *datethin
    command: ["datethin-bridge", "--allow-publish"]
    restart: on-failure
    profiles: ["live-publish"]
