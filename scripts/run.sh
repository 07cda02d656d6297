#!/usr/bin/env bash
# The main job: the whole stack on a batch of synthetic bunches, end to end, on one command.
#
# Installs what is missing (deploy/install-deps.sh), builds (preset `default` unless build/ is
# already configured), starts the six services of deploy/docker-compose.yml on loopback through
# the launcher on a DDS domain of its own, pushes a batch of synthetic bunches (mixed whorls and
# epochs, fixed seed) through perception -> mapping -> planning -> arm with arm-sim on a
# faster-than-real-time SimClock, records every topic with the recorder, stops the stack when the
# generator has every outcome, and prints the summary; the report (HTML + PNG) and the recording
# stay in the run folder. docs/main-job.md explains every figure.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
COUNT=200
SEED=1
SWAY=0
MODELS="$ROOT/models"
OUT=""
DOMAIN=42
RATE_FACTOR=""
WIDTH=640
HEIGHT=480
BUNCH_RATE=""
INSTALL=1
BUILD=1
ALLOW_MISSING=0
PLANNER_CONFIG=""
SCALE=1
RECORDING_FORMAT=sqlite
LIVE_PORT=""
JOBS="${JOBS:-2}"

usage() {
  cat <<EOF
Usage: scripts/run.sh [options]

The whole stack on a batch of synthetic bunches: install, build, run, record, summarise, report.

Options:
  --count N              bunches in the batch (default $COUNT)
  --seed S               run seed: the same seed gives the same bunches (default $SEED)
  --sway                 bunches swing while the arm approaches; the planner re-plans
  --out DIR              run folder: recording.db (or .mcap), report/, stack.log (default build/main-job/<time>)
  --recording-format F   sqlite (default) or mcap: the recorder's file (recorder record --format)
  --models DIR           meta-mapper model folder (default models/ in the repo)
  --allow-missing-models start even without a model per whorl x epoch (those tasks are rejected)
  --domain N             DDS domain id of the run (default $DOMAIN; the tests use 100..229)
  --rate-factor X        simulated seconds per wall second for arm-sim's SimClock (default 20, 4 with --sway)
  --bunch-rate HZ        bunches per simulated second (default: about what one arm keeps up with)
  --planner-config FILE  tdmp-planner config (JSON; keep-out, cut motion and workspace keys, docs/tdmp-planner.md)
  --size WxH             camera frame size (default ${WIDTH}x${HEIGHT})
  --scale N              N instances of sensor-fusion, meta-mapper, tdmp-planner and arm-sim (N arms;
                         each stage instance owns a partition of the task ids, docs/services.md)
  --live PORT            also start the bridge (Foxglove WebSocket + live page) on 127.0.0.1:PORT and
                         print its URL (docs/live.md)
  --no-install           skip deploy/install-deps.sh
  --no-build             use the programs already in build/bin
  -h, --help             this text

Environment: JOBS (build parallelism, default 2).
EOF
}

die() {
  echo "run.sh: $*" >&2
  exit 2
}

while [ $# -gt 0 ]; do
  case "$1" in
    --count) COUNT="${2:?--count needs a value}"; shift 2 ;;
    --seed) SEED="${2:?--seed needs a value}"; shift 2 ;;
    --sway) SWAY=1; shift ;;
    --out) OUT="${2:?--out needs a folder}"; shift 2 ;;
    --models) MODELS="${2:?--models needs a folder}"; shift 2 ;;
    --allow-missing-models) ALLOW_MISSING=1; shift ;;
    --domain) DOMAIN="${2:?--domain needs a value}"; shift 2 ;;
    --rate-factor) RATE_FACTOR="${2:?--rate-factor needs a value}"; shift 2 ;;
    --bunch-rate) BUNCH_RATE="${2:?--bunch-rate needs a value}"; shift 2 ;;
    --planner-config) PLANNER_CONFIG="${2:?--planner-config needs a file}"; shift 2 ;;
    --size) WIDTH="${2%x*}"; HEIGHT="${2#*x}"; shift 2 ;;
    --scale) SCALE="${2:?--scale needs a value}"; shift 2 ;;
    --live) LIVE_PORT="${2:?--live needs a TCP port}"; shift 2 ;;
    --recording-format) RECORDING_FORMAT="${2:?--recording-format needs sqlite or mcap}"; shift 2 ;;
    --no-install) INSTALL=0; shift ;;
    --no-build) BUILD=0; shift ;;
    -h|--help) usage; exit 0 ;;
    *) usage >&2; die "unknown option '$1'" ;;
  esac
done
[[ "$COUNT" =~ ^[0-9]+$ && "$COUNT" -ge 1 ]] || die "--count must be a positive integer, got '$COUNT'"
[[ "$SEED" =~ ^[0-9]+$ ]] || die "--seed must be a non-negative integer, got '$SEED'"
[[ "$DOMAIN" =~ ^[0-9]+$ && "$DOMAIN" -le 230 ]] || die "--domain must be 0..230, got '$DOMAIN'"
[[ "$WIDTH" =~ ^[0-9]+$ && "$HEIGHT" =~ ^[0-9]+$ ]] || die "--size must be WIDTHxHEIGHT, e.g. 640x480"
[[ "$SCALE" =~ ^[0-9]+$ && "$SCALE" -ge 1 && "$SCALE" -le 9 ]] || die "--scale must be 1..9, got '$SCALE'"
[ -z "$LIVE_PORT" ] || [[ "$LIVE_PORT" =~ ^[0-9]+$ && "$LIVE_PORT" -ge 1 && "$LIVE_PORT" -le 65535 ]] ||
  die "--live needs a TCP port (1..65535), got '$LIVE_PORT'"
[[ "$RECORDING_FORMAT" =~ ^(sqlite|mcap)$ ]] || die "--recording-format must be sqlite or mcap, got '$RECORDING_FORMAT'"
# One arm runs one thinning motion at a time: a 2 s approach, the 0.5 s stroke, 0.1 s dwell, 0.5 s
# retreat and 0.3 s settling (docs/tdmp-planner.md), 3.4 s: about 0.28 bunches per simulated second
# keep its queue short, so end-to-end times stay those of one bunch; N arms take N times that.
if [ -z "$BUNCH_RATE" ]; then BUNCH_RATE=$(awk -v n="$SCALE" 'BEGIN { print 0.28 * n }'); fi
# Swaying bunches are filmed at CAMERA_RATE frames per simulated second until their outcome, and
# every frame is a new estimate: a slower clock keeps perception ahead of the camera.
CAMERA_RATE=5
if [ -z "$RATE_FACTOR" ]; then
  if [ "$SWAY" = 1 ]; then RATE_FACTOR=4; else RATE_FACTOR=20; fi
fi

step() { printf '\n== %s\n' "$*"; }
START_S=$(date +%s)

if [ "$INSTALL" = 1 ]; then
  step "install: deploy/install-deps.sh"
  "$ROOT/deploy/install-deps.sh"
fi

BIN="$ROOT/build/bin"
if [ "$BUILD" = 1 ]; then
  step "build (build/, ${JOBS} jobs)"
  if [ ! -f "$ROOT/build/CMakeCache.txt" ]; then
    (cd "$ROOT" && cmake --preset default)
  fi
  cmake --build "$ROOT/build" -j"$JOBS" --target recorder sensor-fusion meta-mapper tdmp-planner arm-sim \
    bunch-generator datethin-launch datethin-report ${LIVE_PORT:+datethin-bridge}
fi
for p in datethin-launch datethin-report recorder sensor-fusion meta-mapper tdmp-planner arm-sim bunch-generator \
    ${LIVE_PORT:+datethin-bridge}; do
  [ -x "$BIN/$p" ] || die "$BIN/$p is missing (run without --no-build)"
done

MODELS="$(cd "$MODELS" 2>/dev/null && pwd || echo "$MODELS")"
shopt -s nullglob
models=("$MODELS"/thinning_*.json)
shopt -u nullglob
MAPPER_ARGS="--models $MODELS"
if [ ${#models[@]} -lt 9 ]; then
  if [ "$ALLOW_MISSING" = 1 ]; then
    echo "run.sh: ${#models[@]} of 9 thinning models in $MODELS; tasks of the missing whorl x epoch are rejected"
    mkdir -p "$MODELS" 2>/dev/null || true
    MAPPER_ARGS="$MAPPER_ARGS --config $(mktemp --suffix=.json)"
    echo '{"allow_missing_models": true}' >"${MAPPER_ARGS##* }"
  else
    die "$MODELS holds ${#models[@]} of the 9 thinning models (thinning_w{W}_e{E}.json, docs/meta-mapper.md); " \
        "train them (docs/main-job.md) or pass --allow-missing-models"
  fi
fi

if [ -z "$OUT" ]; then OUT="$ROOT/build/main-job/$(date +%Y%m%d-%H%M%S)"; fi
mkdir -p "$OUT"
OUT="$(cd "$OUT" && pwd)"
RECORDING="$OUT/recording.$([ "$RECORDING_FORMAT" = mcap ] && echo mcap || echo db)"
LOG="$OUT/stack.log"
rm -f "$RECORDING" "$RECORDING-wal" "$RECORDING-shm" "$RECORDING-journal"

# The generator's camera stands 0.5 m behind the arm's base: the bunch, 1.6 m in front of the
# camera (the distance the datasets are rendered at), then hangs 1.1 m in front of the base, inside
# the HP6's reach (1.45 m from the shoulder). At the camera's default place every goal is out of reach.
echo '{"camera_x_m": -0.5}' >"$OUT/generator.json"
# The generator starts when every sensor-fusion instance and the recorder listen (CameraFrame is volatile).
GEN_ARGS="--config $OUT/generator.json --count $COUNT --seed $SEED --rate $BUNCH_RATE --width $WIDTH --height $HEIGHT --wait-matched $((SCALE + 1))"
# Bunches wait for their outcome on the simulated clock; a whole batch may queue on one arm.
# arm-sim queues at most max_queued_tasks (8) of about 6 s and rejects the rest, and the generator
# offers a lost bunch again after 10 s (3 times): no bunch waits for its outcome longer than this.
GEN_ARGS="$GEN_ARGS --outcome-timeout 180"
if [ "$SWAY" = 1 ]; then GEN_ARGS="$GEN_ARGS --sway --camera-rate $CAMERA_RATE"; fi

# With --scale the first arm owns the clock, the others follow it.
CLOCK_OWNER=arm-sim
if [ "$SCALE" -gt 1 ]; then CLOCK_OWNER=arm-sim-1; fi
step "run: $COUNT bunches (seed $SEED$([ "$SWAY" = 1 ] && echo ', swaying')), domain $DOMAIN, arm-sim at ${RATE_FACTOR}x, frames ${WIDTH}x${HEIGHT}, $SCALE instance(s) per stage"
echo "log: $LOG"
LIVE_ARGS=()
if [ -n "$LIVE_PORT" ]; then
  LIVE_ARGS=(--profile live --extra "bridge=--port $LIVE_PORT")
  echo "live: http://127.0.0.1:$LIVE_PORT/ (the page; Foxglove: open connection, Foxglove WebSocket, ws://127.0.0.1:$LIVE_PORT)"
fi
# A service killed mid-batch restarts (up to 3 times) and the batch goes on (docs/services.md, Faults).
"$BIN/datethin-launch" --domain "$DOMAIN" --exit-with bunch-generator --max-restarts 3 --scale "$SCALE" \
  "${LIVE_ARGS[@]}" \
  --extra "recorder=--out $RECORDING --format $RECORDING_FORMAT" \
  --extra "meta-mapper=$MAPPER_ARGS" \
  --extra "$CLOCK_OWNER=--rate-factor $RATE_FACTOR" \
  --extra "tdmp-planner=${PLANNER_CONFIG:+--config $PLANNER_CONFIG}" \
  --extra "bunch-generator=$GEN_ARGS" >"$LOG" 2>&1 &
LAUNCHER=$!
trap 'kill -INT $LAUNCHER 2>/dev/null || true; wait $LAUNCHER 2>/dev/null || true' INT TERM

# Progress from the generator's log lines until the launcher has stopped the stack.
last=""
while kill -0 "$LAUNCHER" 2>/dev/null; do
  published=$(grep -c '^bunch-generator | .*"bunch published"' "$LOG" 2>/dev/null || true)
  outcomes=$(grep -c '^bunch-generator | .*"outcome" bunch_id' "$LOG" 2>/dev/null || true)
  done_count=$(grep -c '^bunch-generator | .*"outcome" bunch_id=.*status=STATUS_DONE' "$LOG" 2>/dev/null || true)
  line="progress: $(( $(date +%s) - START_S )) s, published ${published:-0}/$COUNT, outcomes ${outcomes:-0}/$COUNT (done ${done_count:-0})"
  if [ "$line" != "$last" ]; then echo "$line"; last="$line"; fi
  sleep 2
done
set +e
wait "$LAUNCHER"
RC=$?
set -e
trap - INT TERM
if [ "$RC" -ne 0 ]; then
  echo "run.sh: the stack ended with exit code $RC (bunch-generator 3: some outcomes never arrived); see $LOG" >&2
  grep -E ' (error|warn|ERROR|WARN)|launcher \|' "$LOG" | tail -n 15 >&2 || true
fi
[ -f "$RECORDING" ] || die "no recording at $RECORDING; see $LOG"

step "summary"
set +e
"$BIN/datethin-report" "$RECORDING" --out "$OUT/report" --exactly-once
REPORT_RC=$?
set -e
echo "stack log          $LOG"
RESTARTS=$("$ROOT/scripts/restarts.sh" "$LOG")
echo "restarts           ${RESTARTS//$'\n'/; }"
echo "took               $(( $(date +%s) - START_S )) s"
if [ "$REPORT_RC" -ne 0 ]; then exit "$REPORT_RC"; fi
exit "$RC"
