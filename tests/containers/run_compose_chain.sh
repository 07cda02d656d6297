#!/usr/bin/env bash
# The containers test (CTest label `containers`, scripts/test-containers.sh): the whole chain as
# containers. The local base image (deploy/base-image.sh, cached), the runtime image with the
# programs of BIN_DIR (deploy/runtime-image.sh), then deploy/docker-compose.yml through podman's
# Docker API socket with docker-compose, on a DDS domain of its own, pushing a batch of COUNT
# bunches with the repo's models; the recording must hold every bunch with exactly one outcome
# (datethin-report --exactly-once). Stops what it starts (compose down, the podman service by pid).
# Exit 77 (CTest skip) when not root or a container tool is missing, saying why.
#
# Usage: tests/containers/run_compose_chain.sh SOURCE_DIR BIN_DIR [COUNT]
set -euo pipefail

SRC="$(cd "${1:?source folder}" && pwd)"
BIN="$(cd "${2:?bin folder}" && pwd)"
COUNT="${3:-12}"
SKIP=77
step_start=0
step() { printf '\n== %s\n' "$*"; step_start=$(date +%s); }
took() { echo "-- $1 took $(( $(date +%s) - step_start )) s"; }
fail() { echo "run_compose_chain: $*" >&2; exit 1; }

if [ "$(id -u)" -ne 0 ]; then echo "SKIP: the containers test needs root (podman, debootstrap); not root here"; exit $SKIP; fi
for tool in podman runc docker-compose debootstrap; do
  command -v "$tool" >/dev/null || { echo "SKIP: $tool is missing (deploy/install-deps.sh --containers)"; exit $SKIP; }
done
for p in recorder bunch-generator sensor-fusion meta-mapper tdmp-planner arm-sim datethin-report; do
  [ -x "$BIN/$p" ] || fail "$BIN/$p is missing (build it first)"
done
export CONTAINERS_CONF="$SRC/deploy/podman-containers.conf"

# A DDS domain no other test holds (the topic tests' lock files, tests/integration/kit): the
# containers share the host's loopback.
# shellcheck source=tests/support/test_domain.sh
. "$SRC/tests/support/test_domain.sh"
claim_test_domain || fail "no free DDS domain id in 100..229"

WORK="/tmp/datethin-containers-test/$$"
rm -rf "$WORK"
mkdir -p "$WORK"
PROJECT="datethin-ct-$$"
SOCK="$WORK/podman.sock"
SERVICE_PID=""
OVERRIDE="$WORK/compose.override.yml"
PASSED=0
cleanup() {
  set +e
  if [ -n "$SERVICE_PID" ]; then
    if [ -f "$OVERRIDE" ]; then
      DOCKER_HOST="unix://$SOCK" timeout 120 docker-compose -p "$PROJECT" -f "$SRC/deploy/docker-compose.yml" \
        -f "$OVERRIDE" down --timeout 10 >>"$WORK/compose.log" 2>&1
    fi
    kill -TERM "$SERVICE_PID" 2>/dev/null
    for _ in $(seq 50); do kill -0 "$SERVICE_PID" 2>/dev/null || break; sleep 0.2; done
    kill -KILL "$SERVICE_PID" 2>/dev/null
    wait "$SERVICE_PID" 2>/dev/null
  fi
  if [ "$PASSED" = 1 ]; then rm -rf "$WORK"; else echo "run_compose_chain: logs kept in $WORK" >&2; fi
}
trap cleanup EXIT
trap 'exit 130' INT TERM

step "base image localhost/debian:bookworm (deploy/base-image.sh: made when missing, else cached)"
timeout 600 "$SRC/deploy/base-image.sh"
took "base image"

step "runtime image localhost/datethin-runtime:latest (deploy/runtime-image.sh --bin $BIN)"
timeout 600 "$SRC/deploy/runtime-image.sh" --bin "$BIN" --tag localhost/datethin-runtime:latest >"$WORK/image.log" 2>&1 ||
  { tail -n 30 "$WORK/image.log" >&2; fail "the runtime image did not build (log $WORK/image.log)"; }
grep '^runtime-image:' "$WORK/image.log"
took "runtime image"

step "podman system service on $SOCK"
# --time: should this script be killed before its cleanup (CTest's timeout), the service still
# ends after 300 s without a client; the steps' timeouts (3 x 600 s) stay below CTest's 2400 s.
podman system service --time=300 "unix://$SOCK" >"$WORK/podman-service.log" 2>&1 &
SERVICE_PID=$!
for _ in $(seq 100); do [ -S "$SOCK" ] && break; sleep 0.1; done
[ -S "$SOCK" ] || fail "podman system service made no socket (log $WORK/podman-service.log)"
export DOCKER_HOST="unix://$SOCK"

# The batch on top of deploy/docker-compose.yml (the one service list): the runtime image, the
# work folder and the models mounted at the same paths, each service's command from the compose
# file with the run's arguments appended (as scripts/run.sh does with the launcher's --extra).
echo '{"camera_x_m": -0.5}' >"$WORK/generator.json"
/usr/bin/python3 - "$SRC/deploy/docker-compose.yml" "$OVERRIDE" "$DOMAIN" "$WORK" "$SRC/models" "$COUNT" <<'PY'
import sys, yaml
compose, override, domain, work, models, count = sys.argv[1:]
extra = {
    "recorder": ["--out", f"{work}/recording.db"],
    "meta-mapper": ["--models", models],
    "arm-sim": ["--rate-factor", "20"],
    "bunch-generator": ["--config", f"{work}/generator.json", "--count", count, "--seed", "5", "--rate", "0.35",
                        "--width", "640", "--height", "480", "--wait-matched", "2",
                        "--outcome-timeout", str(120 + 4 * int(count))],
}
services = yaml.safe_load(open(compose))["services"]
out = {"version": "3.7", "services": {}}
for name, body in services.items():
    out["services"][name] = {
        "image": "localhost/datethin-runtime:latest",
        "command": list(body["command"]) + extra.get(name, []) + ["--domain", domain],
        "volumes": [f"{work}:{work}", f"{models}:{models}:ro"],
    }
missing = set(extra) - set(services)
if missing:
    sys.exit(f"deploy/docker-compose.yml has no service {sorted(missing)}")
yaml.safe_dump(out, open(override, "w"), sort_keys=False)
PY

step "compose up: ${COUNT} bunches, domain $DOMAIN (docker-compose via podman's Docker API)"
set +e
timeout 600 docker-compose -p "$PROJECT" -f "$SRC/deploy/docker-compose.yml" -f "$OVERRIDE" \
  up --no-build --exit-code-from bunch-generator >"$WORK/compose.log" 2>&1
RC=$?
set -e
took "compose run"
if [ "$RC" -ne 0 ]; then
  tail -n 40 "$WORK/compose.log" >&2
  fail "docker-compose up ended with $RC (bunch-generator's exit code; 124: timed out); log $WORK/compose.log"
fi
grep -c '"outcome" bunch_id' "$WORK/compose.log" | sed 's/^/outcomes logged by bunch-generator: /'

step "check: every bunch exactly once (datethin-report --exactly-once)"
[ -f "$WORK/recording.db" ] || fail "no recording at $WORK/recording.db (log $WORK/compose.log)"
"$BIN/datethin-report" "$WORK/recording.db" --out "$WORK/report" --no-plots --exactly-once ||
  fail "datethin-report --exactly-once failed: a bunch without an outcome or with more than one"
bunches=$(/usr/bin/python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["bunches"])' "$WORK/report/summary.json")
[ "$bunches" = "$COUNT" ] || fail "the recording holds $bunches bunches, the batch was $COUNT"
echo "run_compose_chain: $COUNT bunches, each with exactly one outcome, through compose"
PASSED=1
