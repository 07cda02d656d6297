#!/usr/bin/env bash
# The running stack against the DDS floor measured in the same run (issue 8 item 8).
#
#   bench/stack/stack_vs_ddsperf.sh [--domain N] [--count N] [--seconds S] [--out DIR]
#
# 1. ddsperf ping/pong on the loopback config: one-way latency (round trip / 2, median) for a
#    small sample (128 B), 1 MiB, a 640x480 and a 1280x960 bgr8 frame (921,600 and 3,686,400 B),
#    at 20 Hz; the 1280x960 frame also at the stack's frame rate, to one and to two pongs (a camera
#    frame has two readers in the stack); then the same frame one way through this project's typed
#    writer and reader (build/bin/frame_floor), to one and two readers.
# 2. Latency: scripts/run.sh with 1280x960 frames, one bunch at a time, with arm-sim at real time
#    (the stack otherwise idle) and at 20x (the main job's clock, 2000 ArmState a second):
#    per-stage wall latency from the recording (datethin-report), frame to trajectory p50 (goal
#    under 10 ms), each stage's p50 against the floor of the sample it receives; the fusion stage
#    less sensor-fusion's own work (build/bin/fusion_frame_speed) against both frame floors.
# 3. Throughput: 640x480 frames offered at 60 bunches per wall second with 1, 2 and 3 instances
#    per stage (--scale): distinct tasks planned per second from the first frame to the last
#    trajectory (goal 50/s), and whether the recorder kept every sample.
# Needs a built tree (scripts/run.sh builds it) and the shipped models. Prints figures; asserts nothing.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
DOMAIN=61
COUNT=20
SECONDS_PER_SIZE=6
OUT=""
while [ $# -gt 0 ]; do
  case "$1" in
    --domain) DOMAIN="$2"; shift 2 ;;
    --count) COUNT="$2"; shift 2 ;;
    --seconds) SECONDS_PER_SIZE="$2"; shift 2 ;;
    --out) OUT="$2"; shift 2 ;;
    -h|--help) sed -n 2,20p "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "stack_vs_ddsperf.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
OUT="${OUT:-$ROOT/build/bench-stack/$(date +%Y%m%d-%H%M%S)}"
mkdir -p "$OUT"
export CYCLONEDDS_URI="file://$ROOT/deploy/cyclonedds-loopback.xml"
PY=/usr/bin/python3

# --- 1. the DDS floor ---------------------------------------------------------------------
floor_us() {  # size [pongs] [rate] -> one-way median in microseconds (the slowest pong's, with several)
  local size=$1 pongs=${2:-1} rate=${3:-20Hz} pids=() i log
  log="$OUT/ddsperf-$size-x$pongs-$rate.log"
  for ((i = 0; i < pongs; ++i)); do
    ddsperf -i "$DOMAIN" -D $((SECONDS_PER_SIZE + 3)) pong >/dev/null 2>&1 &
    pids+=($!)
  done
  sleep 1
  ddsperf -i "$DOMAIN" -D "$SECONDS_PER_SIZE" ping "$rate" size "$size" 2>/dev/null >"$log" || true
  wait "${pids[@]}" 2>/dev/null || true
  # Statistics lines, one per pong each second: "[pid] T.TTT  peer size S mean Mus min ... 50% Xus ...".
  # Per second the slowest pong's median, then the median over the seconds after the first;
  # round trip -> one way.
  $PY - "$log" <<'PYEOF'
import re, statistics, sys
per_second = {}
for line in open(sys.argv[1]):
    m = re.search(r"^\[\d+\]\s+(\S+)\s.* 50% ([0-9.]+)us", line)
    if m:
        per_second[m.group(1)] = max(per_second.get(m.group(1), 0.0), float(m.group(2)))
values = list(per_second.values())[1:] or list(per_second.values())
print(statistics.median(values) / 2 if values else 0)
PYEOF
}
# The latency run offers frames at BUNCH_RATE per simulated second on a RATE_FACTOR clock (passed
# to scripts/run.sh below); the DDS floor grows as the rate falls (the cores idle between samples:
# at 1 Hz a 3.7 MB round trip takes about twice what it takes at 20 Hz here), so the frame's floor
# is measured at that wall rate too.
BUNCH_RATE=0.28
RATE_FACTOR=20
STACK_RATE=$(awk -v b="$BUNCH_RATE" -v f="$RATE_FACTOR" 'BEGIN { printf "%gHz", b * f }')
echo "== DDS floor (ddsperf ping/pong, loopback config, ${SECONDS_PER_SIZE} s per size; one way = round trip / 2)"
declare -A FLOOR
for size in 128 1048576 921600 3686400; do
  FLOOR[$size]=$(floor_us "$size")
  printf '  %9d B  at 20 Hz                         one-way p50 %8.1f us\n' "$size" "${FLOOR[$size]}"
done
# In the stack a camera frame has two readers (sensor-fusion and the recorder).
FRAME_AT_RATE=$(floor_us 3686400 1 "$STACK_RATE")
FRAME2_AT_RATE=$(floor_us 3686400 2 "$STACK_RATE")
printf '  %9d B  at %-8s (the stack'"'"'s rate)       one-way p50 %8.1f us\n' 3686400 "$STACK_RATE" "$FRAME_AT_RATE"
printf '  %9d B  at %-8s to two readers          one-way p50 %8.1f us (the slower of the two pongs)\n' 3686400 \
  "$STACK_RATE" "$FRAME2_AT_RATE"

# The same frame through this project's typed writer and reader (build/bin/frame_floor): ddsperf's
# figure is half a round trip of its own sample type; this is one way, from the writer's wall stamp
# to after the typed take, as the generator and sensor-fusion do it.
typed_floor_ms() {  # readers -> the slowest reader's median one-way time in ms
  local readers=$1 pids=() i
  for ((i = 0; i < readers; ++i)); do
    "$ROOT/build/bin/frame_floor" read --domain "$DOMAIN" --count 40 >"$OUT/frame_floor-x$readers-$i.log" 2>&1 &
    pids+=($!)
  done
  "$ROOT/build/bin/frame_floor" write --domain "$DOMAIN" --count 40 --readers "$readers" \
    --rate "${STACK_RATE%Hz}" >"$OUT/frame_floor-x$readers-write.log" 2>&1 || true
  wait "${pids[@]}" 2>/dev/null || true
  cat "$OUT"/frame_floor-x"$readers"-[0-9]*.log | awk '$1 == "receive_ms" { if ($3 > m) m = $3 } END { print m + 0 }'
}
TYPED1=0
TYPED2=0
if [ -x "$ROOT/build/bin/frame_floor" ]; then
  TYPED1=$(typed_floor_ms 1)
  TYPED2=$(typed_floor_ms 2)
  printf '  %9d B  at %-8s typed write -> take (frame_floor)  one-way p50 %8.3f ms, to two readers %.3f ms\n' \
    3686400 "$STACK_RATE" "$TYPED1" "$TYPED2"
fi

# --- 2. latency, 1280x960, one bunch at a time ----------------------------------------------
# sensor-fusion's own work per 1280x960 frame, in-process (no DDS): subtracted from the fusion
# stage, the rest is what DDS and sharing the cores cost it.
OWN_MS=0
if [ -x "$ROOT/build/bin/fusion_frame_speed" ]; then
  "$ROOT/build/bin/fusion_frame_speed" 18 1280 960 3 >"$OUT/fusion_frame_speed.log" 2>&1 || true
  OWN_MS=$(awk '/on_sonar \+ on_frame/ { for (i = 1; i <= NF; ++i) if ($i == "median") print $(i + 1) }' \
    "$OUT/fusion_frame_speed.log")
  OWN_MS=${OWN_MS:-0}
fi
# Twice: arm-sim at real time (the stack otherwise idle: ArmState at the arm's 100 Hz control rate),
# and at 20x, the main job's clock, where the arm's 100 Hz of simulated time are 2000 ArmState a
# second that the planner and the recorder take while the frame is in flight.
latency_run() {  # rate_factor bunch_rate label
  local rf=$1 rate=$2 dir="$OUT/latency-x$1"
  echo "== stack latency: $COUNT bunches, 1280x960, one at a time, arm-sim at ${rf}x ($3; frames at $(awk -v b="$rate" -v f="$rf" 'BEGIN { printf "%g", b * f }') Hz)"
  bash "$ROOT/scripts/run.sh" --no-install --no-build --count "$COUNT" --size 1280x960 --domain "$DOMAIN" \
    --bunch-rate "$rate" --rate-factor "$rf" --out "$dir" >"$dir.log" 2>&1 || echo "  (run.sh exit $?; see $dir.log)"
  $PY - "$dir/report/summary.json" "${FLOOR[128]}" "${FLOOR[3686400]}" "$FRAME_AT_RATE" "$FRAME2_AT_RATE" \
    "$OWN_MS" "$TYPED2" <<'PYEOF'
import json, sys
j = json.load(open(sys.argv[1]))
small, frame, frame_rate, frame2_rate = (float(a) / 1000.0 for a in sys.argv[2:6])
own = float(sys.argv[6])
typed2 = float(sys.argv[7])
floors = {"fusion": frame, "mapper": small, "planner": small, "frame to plan": frame + 2 * small}
for s in j["latency_ms"]:
    key = s["stage"].split(":")[0]
    w = s["wall_ms"]
    line = f"  {s['stage']:<52} p50 {w['p50']:8.3f} ms  p99 {w['p99']:8.3f} ms"
    if key in floors and floors[key] > 0:
        line += f"   {w['p50'] / floors[key]:6.1f}x the DDS floor ({floors[key]:.3f} ms; includes the stage's own work)"
    print(line)
    if key == "fusion" and own > 0:
        over = w["p50"] - own
        print(f"    fusion's own work {own:.3f} ms (fusion_frame_speed, in-process): the rest, {over:.3f} ms, is "
              f"{over / frame:.1f}x the 20 Hz floor, {over / frame_rate:.1f}x the floor at the 20x stack's rate and "
              f"{over / frame2_rate:.1f}x that floor to two readers ({frame2_rate:.3f} ms; goal at most 2x)")
        if typed2 > 0:
            print(f"    against the typed write -> take floor to two readers ({typed2:.3f} ms, frame_floor): "
                  f"{over / typed2:.1f}x")
for topic, d in sorted(j.get("transit_to_recorder_ms", {}).items()):
    print(f"  to the recorder: {topic:<16} p50 {d['p50']:8.3f} ms (n={d['count']})")
PYEOF
}
latency_run 1 "$BUNCH_RATE" "the stack otherwise idle"
latency_run "$RATE_FACTOR" "$BUNCH_RATE" "the main job's clock"

# --- 3. throughput, 640x480, 1..3 instances per stage ---------------------------------------
echo "== throughput: 640x480 offered at 60 bunches/s of wall time (3 per simulated second at 20x)"
for scale in 1 2 3; do
  bash "$ROOT/scripts/run.sh" --no-install --no-build --count 300 --bunch-rate 3 --scale "$scale" \
    --domain "$DOMAIN" --out "$OUT/throughput-$scale" >"$OUT/throughput-$scale.log" 2>&1 ||
    echo "  (run.sh exit $?; see $OUT/throughput-$scale.log)"
  $PY - "$OUT/throughput-$scale/report/summary.json" "$scale" <<'PYEOF'
import json, sys
j = json.load(open(sys.argv[1]))
lat = {s["stage"].split(":")[0]: s["wall_ms"] for s in j["latency_ms"]}
print(f"  {sys.argv[2]} instance(s): {j.get('plan_throughput_tasks_per_s', 0):6.1f} tasks planned/s "
      f"({j.get('planned_tasks', 0)} tasks), frame to plan p50 {lat['frame to plan']['p50']:.2f} ms "
      f"p99 {lat['frame to plan']['p99']:.2f} ms, recorded samples {sum(j['samples_per_topic'].values())}")
PYEOF
done
echo "figures and logs: $OUT"
