#!/usr/bin/env bash
# Ten times the nominal load (issue 9 item 5; DESIGN.md 6: nominal is 10 frames/s) on the whole
# stack, bounded in time, stopping by itself:
#
#   bench/load/ten_times_nominal.sh [--seconds S] [--frame-rate F] [--size WxH] [--domain N] [--out DIR]
#                                   [--recording-format sqlite|mcap] [--live-stalled PORT]
#
# scripts/run.sh offers S x F bunches (one camera frame and sonar reading each, 640x480 by default)
# at F per wall second (arm-sim's clock at 20x, so F/20 per simulated second); arm-sim keeps at most
# max_queued_tasks waiting and rejects the rest as "arm busy". Meanwhile it samples every service's
# resident memory (VmRSS of the launcher's children) every 2 s, and a topic echo keeps every
# ServiceStatus. Prints: resident memory per service over the second half (from S/2 s: the first
# half fills queues and histories) and the accounting of every CameraFrame and SonarReading:
# published by the generator = taken by sensor-fusion + counted dropped there, and = written by the
# recorder + dropped by its bounded queue (the disk behind) + counted lost before it (DDS plus the
# gaps in the writers' sequence numbers). --live-stalled PORT also runs the bridge (run.sh --live)
# with one client that subscribes to every channel and never reads (bench/live/stalled_client.py):
# the bridge's memory is then among the figures. Needs a built tree. Prints figures; asserts nothing.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
SECONDS_TOTAL=60
FRAME_RATE=100
SIZE=640x480
DOMAIN=63
OUT=""
FORMAT=sqlite
LIVE_PORT=""
while [ $# -gt 0 ]; do
  case "$1" in
    --seconds) SECONDS_TOTAL="$2"; shift 2 ;;
    --frame-rate) FRAME_RATE="$2"; shift 2 ;;
    --size) SIZE="$2"; shift 2 ;;
    --domain) DOMAIN="$2"; shift 2 ;;
    --out) OUT="$2"; shift 2 ;;
    --recording-format) FORMAT="$2"; shift 2 ;;
    --live-stalled) LIVE_PORT="$2"; shift 2 ;;
    -h|--help) sed -n 2,19p "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "ten_times_nominal.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
OUT="${OUT:-$ROOT/build/bench-load/$(date +%Y%m%d-%H%M%S)}"
mkdir -p "$OUT"
BIN="$ROOT/build/bin"
export CYCLONEDDS_URI="file://$ROOT/deploy/cyclonedds-loopback.xml"
COUNT=$((SECONDS_TOTAL * FRAME_RATE))
BUNCH_RATE=$(awk -v f="$FRAME_RATE" 'BEGIN { printf "%.4f", f / 20.0 }')

echo "== load: $COUNT bunches at $FRAME_RATE frames/s for $SECONDS_TOTAL s, $SIZE, $FORMAT recording, domain $DOMAIN, out $OUT"
"$BIN/datethin-topic" --domain "$DOMAIN" echo ServiceStatus --timeout $((SECONDS_TOTAL * 4 + 120)) \
  >"$OUT/status.jsonl" 2>/dev/null &
ECHO=$!
bash "$ROOT/scripts/run.sh" --no-install --no-build --count "$COUNT" --bunch-rate "$BUNCH_RATE" --size "$SIZE" \
  --rate-factor 20 --domain "$DOMAIN" --recording-format "$FORMAT" --out "$OUT/run" \
  ${LIVE_PORT:+--live "$LIVE_PORT"} >"$OUT/run.log" 2>&1 &
RUN=$!
STALLED=""
if [ -n "$LIVE_PORT" ]; then
  /usr/bin/python3 "$ROOT/bench/live/stalled_client.py" "$LIVE_PORT" "$((SECONDS_TOTAL * 4 + 60))" \
    2>"$OUT/stalled_client.log" &
  STALLED=$!
fi
trap 'kill -INT $RUN 2>/dev/null || true; kill $ECHO ${STALLED:+$STALLED} 2>/dev/null || true' INT TERM
T0=$SECONDS
echo "t_s,service,rss_kib" >"$OUT/rss.csv"
while kill -0 "$RUN" 2>/dev/null; do
  launcher=$(pgrep -P "$RUN" -x datethin-launch || true)
  if [ -n "$launcher" ]; then
    for pid in $(pgrep -P "$launcher" || true); do
      name=$(cat "/proc/$pid/comm" 2>/dev/null || true)
      rss=$(awk '/^VmRSS:/ { print $2 }' "/proc/$pid/status" 2>/dev/null || true)
      [ -n "$name" ] && [ -n "$rss" ] && echo "$((SECONDS - T0)),$name,$rss" >>"$OUT/rss.csv"
    done
  fi
  sleep 2
done
set +e
wait "$RUN"
RUN_RC=$?
set -e
kill "$ECHO" ${STALLED:+"$STALLED"} 2>/dev/null || true
wait "$ECHO" ${STALLED:+"$STALLED"} 2>/dev/null || true
echo "  run.sh exit $RUN_RC after $((SECONDS - T0)) s (log $OUT/run.log)"
grep -E "^bunches|STATUS_|^throughput" "$OUT/run.log" | sed 's/^/  /' | head -12 || true
"$BIN/recorder" info "$OUT/run/recording.$([ "$FORMAT" = mcap ] && echo mcap || echo db)" >"$OUT/recording-info.txt" 2>&1 || true

/usr/bin/python3 - "$OUT" "$SECONDS_TOTAL" <<'PYEOF'
import csv, json, sys, collections
out, total_s = sys.argv[1], float(sys.argv[2])
warm = total_s / 2.0  # the first half warms up (queues and histories fill); the second must be flat
rss = collections.defaultdict(list)
for row in csv.DictReader(open(f"{out}/rss.csv")):
    rss[row["service"]].append((int(row["t_s"]), int(row["rss_kib"])))
print(f"== resident memory (MiB): at {warm:.0f} s (after warm-up), highest after it, at the end")
for name, series in sorted(rss.items()):
    after = [v for t, v in series if t >= warm]
    if not after:
        continue
    first, peak, last = after[0] / 1024, max(after) / 1024, after[-1] / 1024
    print(f"  {name:<16} {first:8.1f} {peak:8.1f} {last:8.1f}   growth after warm-up {peak - first:+7.1f}")
final = {}
for line in open(f"{out}/status.jsonl"):
    try:
        s = json.loads(line)
    except ValueError:
        continue
    s = s.get("sample", s)
    key = (s["service"], s["instance"])
    if key not in final or s["header"]["sequence_number"] > final[key]["header"]["sequence_number"]:
        final[key] = s
def counter(s, name):
    return next((c["value"] for c in s.get("counters", []) if c["name"] == name), 0)
info = {}
for line in open(f"{out}/recording-info.txt"):
    f = line.split()
    if len(f) >= 9 and f[2].isdigit():
        info[f[0]] = dict(received=int(f[4]), written=int(f[5]), dropped=int(f[6]), lost=int(f[7]), rejected=int(f[8]))
gen = next((s for (svc, _), s in final.items() if svc == "bunch-generator"), None)
fus = [s for (svc, _), s in final.items() if svc == "sensor-fusion"]
print("== accounting (final ServiceStatus of each service; the recording's topic_stats)")
for topic, pub_counter in (("CameraFrame", "frames.published"), ("SonarReading", None)):
    published = counter(gen, pub_counter) if (gen and pub_counter) else None
    rec = info.get(topic, {})
    fused_dropped = sum(counter(s, f"dropped.{topic}") for s in fus)
    line = f"  {topic:<13}"
    if published is not None:
        line += f" published {published:6d}"
    accounted = rec.get("written", 0) + rec.get("dropped", 0) + rec.get("lost", 0)
    line += (f" | recorder: written {rec.get('written', 0):6d} + queue full {rec.get('dropped', 0):5d}"
             f" + lost {rec.get('lost', 0):5d} = {accounted:6d}")
    line += f" | sensor-fusion dropped {fused_dropped:5d}"
    if published is not None:
        unaccounted = published - accounted
        line += f" | recorder unaccounted {unaccounted:+d}"
    print(line)
print("== dropped and rejected per service (final status)")
for (svc, inst), s in sorted(final.items()):
    drops = {c["name"]: c["value"] for c in s.get("counters", []) if c["name"].startswith(("dropped.", "rejected.", "queue_full.", "client_queue_full.", "retired."))}
    print(f"  {inst:<18} state {s['state']:<17} received {s['received']:7d} dropped {s['dropped']:6d} rejected {s['rejected']:6d} {drops if drops else ''}")
PYEOF
