# The stack's services: one list, used by docker-compose (containers, see deploy/Dockerfile) and by
# the native launcher (build/bin/datethin-launch), which reads this same file.
#
# Every service uses the host network and the loopback DDS config, so the containers and the
# native processes talk the same way. `command` starts with the program name; the launcher finds
# it in build/bin, the image in /opt/datethin/bin (on PATH). The containers test
# (tests/containers/run_compose_chain.sh) runs this file with the runtime image; docs/deployment.md.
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

  meta-mapper:
    <<: *datethin
    command: ["meta-mapper"]
    restart: on-failure

  tdmp-planner:
    <<: *datethin
    command: ["tdmp-planner"]
    restart: on-failure

  arm-sim:
    <<: *datethin
    command: ["arm-sim", "--instance", "arm-1"]
    restart: on-failure

  bunch-generator:
    <<: *datethin
    command: ["bunch-generator", "--count", "200", "--mix", "--seed", "1"]
    restart: "no"
