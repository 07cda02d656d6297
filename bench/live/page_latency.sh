#!/usr/bin/env bash
# The live page's goals (issue 21), in one run of the stack at 640x480 and 10 frames/s (the
# nominal load, DESIGN.md 6: 10 bunches per wall second, one frame each, arm-sim's clock at 20x;
# the arm takes what it can and refuses the rest as busy, every frame is still planned):
#
#   bench/live/page_latency.sh [--seconds S] [--domain N] [--port P] [--out DIR] [--browser-nice N]
#                              [--clients browsers|readers]
#
# The run (scripts/run.sh --live P) goes S/2 s with no browser, then S/2 s with two headless
# Chromium pages (tests/node/live_page.mjs --hold-ms) on the bridge, then stops. Prints: the frame
# rate, the frame-to-page latency (the frame's header wall time to the page's receipt, as the page
# measures it) p50/p90 per browser, and the stack's frame-to-trajectory latency (the frame's
# header wall time to its Trajectory's, matched by task and revision as datethin-report does) p50
# without and with the browsers, and their ratio, and the CPU each program took in each half.
# The browsers share this machine's cores with the stack; --browser-nice 19 runs them at the lowest
# priority, the nearest this machine comes to browsers on the operator's own computer.
# --clients readers connects two Node clients that read and parse what the page reads
# (tests/node/bridge_reader.mjs) instead: the bridge's own share, without a browser's. Needs a
# built tree and chromium. Prints figures; asserts nothing.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
SECONDS_TOTAL=60
DOMAIN=64
PORT=8799
OUT=""
BROWSER_NICE=0
CLIENTS=browsers
while [ $# -gt 0 ]; do
  case "$1" in
    --seconds) SECONDS_TOTAL="$2"; shift 2 ;;
    --domain) DOMAIN="$2"; shift 2 ;;
    --port) PORT="$2"; shift 2 ;;
    --out) OUT="$2"; shift 2 ;;
    --browser-nice) BROWSER_NICE="$2"; shift 2 ;;
    --clients) CLIENTS="$2"; shift 2 ;;
    -h|--help) sed -n 2,19p "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "page_latency.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
OUT="${OUT:-$ROOT/build/bench-live/$(date +%Y%m%d-%H%M%S)}"
mkdir -p "$OUT"
HALF=$((SECONDS_TOTAL / 2))
now_ns() { date +%s%N; }
# CPU seconds of every process so far (pid, program, seconds), for where the time went per phase.
cpu_snapshot() { ps -eo pid=,comm=,times= >"$OUT/cpu-$1.txt"; }

ECHOS=()
echo "== live: ${SECONDS_TOTAL} s at 640x480 and 10 frames/s, bridge on port $PORT, domain $DOMAIN, out $OUT"
# What the stack's latency is computed from: every TaskParameters and Trajectory as JSON, and the
# frames' header wall times from the recording (below).
for topic in TaskParameters Trajectory; do
  "$ROOT/build/bin/datethin-topic" --domain "$DOMAIN" echo "$topic" --timeout $((SECONDS_TOTAL * 2 + 120)) \
    >"$OUT/$topic.jsonl" 2>/dev/null &
  ECHOS+=($!)
done
# More bunches than the run lasts: it is stopped after S seconds.
bash "$ROOT/scripts/run.sh" --no-install --no-build --live "$PORT" --rate-factor 20 --bunch-rate 0.5 \
  --size 640x480 --count $((SECONDS_TOTAL * 10 + 200)) --domain "$DOMAIN" --out "$OUT/run" >"$OUT/run.log" 2>&1 &
RUN=$!
PAGES=()
# run.sh stops its stack on TERM (a background job ignores INT).
trap 'kill -TERM $RUN 2>/dev/null || true; for p in "${PAGES[@]}" "${ECHOS[@]}"; do kill "$p" 2>/dev/null || true; done' INT TERM
until grep -q '"bunch published"' "$OUT/run/stack.log" 2>/dev/null; do
  kill -0 "$RUN" 2>/dev/null || { tail -n 20 "$OUT/run.log" >&2; echo "page_latency.sh: the run ended early" >&2; exit 1; }
  sleep 0.5
done
A0=$(now_ns)
cpu_snapshot a0
echo "  without browsers for $HALF s"
sleep "$HALF"
A1=$(now_ns)
cpu_snapshot a1
echo "  two $CLIENTS for $HALF s (nice $BROWSER_NICE)"
for i in 1 2; do
  if [ "$CLIENTS" = readers ]; then
    nice -n "$BROWSER_NICE" node "$ROOT/tests/node/bridge_reader.mjs" "ws://127.0.0.1:$PORT" "$HALF" \
      >"$OUT/page-$i.json" 2>"$OUT/page-$i.err" &
  else
    nice -n "$BROWSER_NICE" node "$ROOT/tests/node/live_page.mjs" "http://127.0.0.1:$PORT/" "$OUT/page-$i.png" \
      60000 --hold-ms $(((HALF - 5) * 1000)) >"$OUT/page-$i.json" 2>"$OUT/page-$i.err" &
  fi
  PAGES+=($!)
done
sleep 5  # the browsers start and connect
B0=$(now_ns)
cpu_snapshot b0
sleep $((HALF - 10))
B1=$(now_ns)
cpu_snapshot b1
for p in "${PAGES[@]}"; do wait "$p" || echo "  a browser ended with $? (see $OUT/page-*.err)"; done
kill -TERM "$RUN" 2>/dev/null || true
wait "$RUN" 2>/dev/null || true
for p in "${ECHOS[@]}"; do kill "$p" 2>/dev/null || true; wait "$p" 2>/dev/null || true; done
REC="$OUT/run/recording.db"
[ -f "$REC" ] || { echo "page_latency.sh: no recording at $REC" >&2; exit 1; }

/usr/bin/python3 - "$OUT" "$REC" "$A0" "$A1" "$B0" "$B1" "$CLIENTS" <<'PYEOF'
import json, sqlite3, struct, sys
out, rec = sys.argv[1], sys.argv[2]
a0, a1, b0, b1 = map(int, sys.argv[3:7])
def rows(topic):
    with open(f"{out}/{topic}.jsonl") as f:
        for line in f:
            try:
                s = json.loads(line)
            except ValueError:
                continue
            yield s.get("sample", s)
def frame_key_and_wall(blob):
    # XCDR1 little-endian after the 4-byte encapsulation: Header (producer, instance: strings;
    # sequence_number, source_time_ns, wall_time_ns: 8-byte aligned), camera_id, frame_sequence.
    body, at = blob[4:], 0
    def string():
        nonlocal at
        at = (at + 3) & ~3
        n = struct.unpack_from("<I", body, at)[0]
        text = body[at + 4:at + 4 + n - 1].decode()
        at += 4 + n
        return text
    def u64(fmt="<Q"):
        nonlocal at
        at = (at + 7) & ~7
        v = struct.unpack_from(fmt, body, at)[0]
        at += 8
        return v
    string(); string(); u64(); u64("<q")
    wall = u64("<q")
    camera = string()
    return (camera, u64()), wall
db = sqlite3.connect(f"file:{rec}?mode=ro", uri=True)
frames = {}
for (prefix,) in db.execute("SELECT substr(data, 1, 256) FROM samples JOIN topics ON topics.id = topic_id "
                            "WHERE topics.name = 'CameraFrame'"):
    key, wall = frame_key_and_wall(bytes(prefix))
    frames[key] = wall
params = {(s["task_id"], s["revision"]): (s["camera_id"], s["frame_sequence"]) for s in rows("TaskParameters")}
without, with_browsers = [], []
for t in rows("Trajectory"):
    key = params.get((t["task_id"], t["revision"]))
    if key is None or key not in frames:
        continue
    f_ns = frames[key]
    ms = (t["header"]["wall_time_ns"] - f_ns) / 1e6
    if a0 <= f_ns < a1:
        without.append(ms)
    elif b0 <= f_ns < b1:
        with_browsers.append(ms)
def q(v, p):
    # The project's quantile (datethin/runtime/quantile.hpp): linear between closest ranks.
    v = sorted(v)
    if not v:
        return float("nan")
    r = p * (len(v) - 1)
    lo = int(r)
    hi = min(lo + 1, len(v) - 1)
    return v[lo] + (r - lo) * (v[hi] - v[lo])
in_a = sum(1 for ns in frames.values() if a0 <= ns < a1)
in_b = sum(1 for ns in frames.values() if b0 <= ns < b1)
print(f"== frames: {in_a / ((a1 - a0) / 1e9):.1f} frames/s without browsers, {in_b / ((b1 - b0) / 1e9):.1f} with")
print("== frame to page (ms; the page's receipt of the frame's JPEG against the frame's header wall time)")
for i in (1, 2):
    try:
        r = json.loads(open(f"{out}/page-{i}.json").read().splitlines()[0])
    except (OSError, IndexError, ValueError):
        print(f"  browser {i}: no report")
        continue
    lat = r.get("frame_latency_ms") or []
    print(f"  client {i}: p50 {q(lat, 0.5):6.1f}  p90 {q(lat, 0.9):6.1f}  n {len(lat):4d}  "
          f"painted {r.get('frames_painted', '-')}  errors {len(r.get('errors', []))}")
print("== stack: frame to trajectory (ms, wall; datethin-report's 'frame to plan')")
print(f"  (the clients: two {sys.argv[7]})")
pa, pb = q(without, 0.5), q(with_browsers, 0.5)
print(f"  without browsers  p50 {pa:6.2f}  p90 {q(without, 0.9):6.2f}  n {len(without)}")
print(f"  two browsers      p50 {pb:6.2f}  p90 {q(with_browsers, 0.9):6.2f}  n {len(with_browsers)}")
print(f"  ratio (with / without) p50 {pb / pa:.3f}")
def cpu(name):
    out_map = {}
    for line in open(f"{out}/cpu-{name}.txt"):
        f = line.split()
        if len(f) >= 3:
            out_map[f[0]] = (f[1], int(f[2]))
    return out_map
def per_program(start, end, seconds):
    s0, s1 = cpu(start), cpu(end)
    use = {}
    for pid, (comm, t) in s1.items():
        before = s0.get(pid, (comm, 0))[1]
        use[comm] = use.get(comm, 0) + t - before
    return {k: 100.0 * v / seconds for k, v in use.items() if v > 0}
print("== CPU per program (% of one core; 2 cores here), without and with the browsers")
a_use = per_program("a0", "a1", (a1 - a0) / 1e9)
b_use = per_program("b0", "b1", (b1 - b0) / 1e9)
for name in sorted(set(a_use) | set(b_use), key=lambda n: -b_use.get(n, 0))[:12]:
    print(f"  {name:<18} {a_use.get(name, 0):6.1f} {b_use.get(name, 0):6.1f}")
print(f"  {'all':<18} {sum(a_use.values()):6.1f} {sum(b_use.values()):6.1f}")
PYEOF
