#!/usr/bin/env bash
# The recorder alone, through DDS: a local publisher (bench/stack's frame_floor, the generator's
# typed writer) offers CameraFrames at a fixed rate to `recorder record`, once per format:
#
#   bench/recording/recorder_at_rate.sh [--rate HZ] [--seconds S] [--size WxH] [--domain N]
#                                       [--formats "sqlite mcap"] [--compression none|zstd|lz4]
#                                       [--dir DIR]
#
# --rate 100 --size 640x480 is ten times the nominal camera load (90 MB/s) without the rest of the
# stack; a rate above what the writer can send (e.g. 1000) offers as fast as DDS carries frames. Per
# format it prints the frames offered, written, dropped by the recorder's full queue and lost before
# it (gaps in the writer's sequence numbers), and ingest = sample bytes written over the time from
# the first frame to the recorder's exit plus an fdatasync of the file, beside the disk's own
# sequential rate (dd bs=4M conv=fdatasync over as many bytes) measured just before it in the same
# folder. Needs a built tree (frame_floor, recorder). Prints figures; asserts nothing.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
RATE=100
SECONDS_TOTAL=60
SIZE=640x480
DOMAIN=62
FORMATS="sqlite mcap"
COMPRESSION=none
DIR="$ROOT/build/bench-recorder"
while [ $# -gt 0 ]; do
  case "$1" in
    --rate) RATE="$2"; shift 2 ;;
    --seconds) SECONDS_TOTAL="$2"; shift 2 ;;
    --size) SIZE="$2"; shift 2 ;;
    --domain) DOMAIN="$2"; shift 2 ;;
    --formats) FORMATS="$2"; shift 2 ;;
    --compression) COMPRESSION="$2"; shift 2 ;;
    --dir) DIR="$2"; shift 2 ;;
    -h|--help) sed -n 2,15p "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "recorder_at_rate.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
BIN="$ROOT/build/bin"
for p in recorder frame_floor; do
  [ -x "$BIN/$p" ] || { echo "recorder_at_rate.sh: no $BIN/$p; build first" >&2; exit 2; }
done
export CYCLONEDDS_URI="file://$ROOT/deploy/cyclonedds-loopback.xml"
mkdir -p "$DIR"
WIDTH="${SIZE%x*}"
HEIGHT="${SIZE#*x}"
COUNT=$(awk -v r="$RATE" -v s="$SECONDS_TOTAL" 'BEGIN { printf "%d", r * s }')
FRAME_BYTES=$((WIDTH * HEIGHT * 3))
OFFERED_MIB=$((COUNT * FRAME_BYTES / 1048576))
echo "== recorder at $RATE frames/s of $SIZE for $SECONDS_TOTAL s ($COUNT frames, $OFFERED_MIB MiB), chunks $COMPRESSION, domain $DOMAIN, in $DIR"

REC=""
cleanup() { [ -n "$REC" ] && kill -INT "$REC" 2>/dev/null || true; }
trap cleanup EXIT INT TERM

dd_mib_s() {
  local out
  out=$(dd if=/dev/zero of="$DIR/dd.bin" bs=4M count=$(( (OFFERED_MIB + 3) / 4 )) conv=fdatasync 2>&1 | tail -n 1)
  rm -f "$DIR/dd.bin"
  awk '{ for (i = 1; i <= NF; ++i) if ($i == "copied,") { printf "%.1f", $1 / 1048576 / $(i + 1); exit } }' <<<"$out"
}

printf "%-7s %8s %8s %8s %7s %6s %10s %10s %7s\n" format offered written "q.full" lost "fps" "ingest" "dd" "x dd"
for format in $FORMATS; do
  file="$DIR/rec.$([ "$format" = mcap ] && echo mcap || echo db)"
  rm -f "$file" "$file-wal" "$file-shm" "$file-journal"
  dd=$(dd_mib_s)
  "$BIN/recorder" --domain "$DOMAIN" record --topics CameraFrame --format "$format" \
    --compression "$COMPRESSION" --out "$file" >"$DIR/recorder-$format.log" 2>&1 &
  REC=$!
  "$BIN/frame_floor" write --domain "$DOMAIN" --count "$COUNT" --rate "$RATE" --readers 1 \
    --width "$WIDTH" --height "$HEIGHT" >"$DIR/writer-$format.log" 2>&1
  t_written=$(date +%s.%N)
  kill -INT "$REC"
  wait "$REC" || true
  REC=""
  sync -d "$file"
  t1=$(date +%s.%N)
  info=$("$BIN/recorder" info "$file")
  line=$(awk '$1 == "CameraFrame"' <<<"$info")
  # The first to the last frame received, as the recording says; then the stop and the fdatasync.
  span=$(awk '$1 == "duration:" { print $2 }' <<<"$info")
  written=$(awk '{ print $3 }' <<<"$line")
  dropped=$(awk '{ print $7 }' <<<"$line")
  lost=$(awk '{ print $8 }' <<<"$line")
  awk -v f="$format" -v n="$COUNT" -v w="$written" -v q="$dropped" -v l="$lost" -v b="$FRAME_BYTES" \
      -v span="$span" -v tw="$t_written" -v t1="$t1" -v dd="$dd" 'BEGIN {
    send_s = span; total_s = span + (t1 - tw)
    ingest = w * b / 1048576 / total_s
    printf "%-7s %8d %8d %8d %7d %6.1f %6.1f MiB/s %6.1f MiB/s %6.2fx\n", f, n, w, q, l, n / send_s, ingest, dd, (dd > 0 ? ingest / dd : 0)
  }'
  rm -f "$file" "$file-wal" "$file-shm" "$file-journal"
done
echo "fps: frames per second from the first to the last received; ingest adds the recorder's stop and an fdatasync"
