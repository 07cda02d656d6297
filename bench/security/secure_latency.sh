#!/usr/bin/env bash
# Small-sample round-trip latency with DDS Security on and off (issue 9 goal: security on costs at
# most 2.5x the latency of security off). ddsperf ping/pong (cyclonedds-tools) over the loopback
# config; the secure runs add a Cyclone DDS Security fragment made by deploy/security/make-security.sh
# with a `ddsperf` identity granted only the DDSPerf* topics, in two governances:
#   secure       the project's default: authenticated join; discovery, liveliness, submessages
#                (metadata) and payloads (data) all ENCRYPT
#   secure-sign  the same with --metadata-protection SIGN: payloads encrypted, submessages signed
# The three modes alternate within each run so all see the same machine load.
#
#   bench/security/secure_latency.sh [--seconds N] [--runs R] [--size BYTES] [--domain ID] [--keep DIR]
#
# Defaults: 10 s per run, 3 runs of each, 12-byte samples (ddsperf's KS minimum), domain 230 (the topic tests take 100-229).
# Prints, per run, the median over the run's one-second windows of ddsperf's median and mean
# round-trip time (the first 2 s, discovery and handshakes, are left out), then the medians over the
# runs and each secure mode's ratio to plain. Everything runs on 127.0.0.1; both processes end by themselves.
set -euo pipefail

here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
seconds=10
runs=3
size=12
domain=230
keep=""
while [ $# -gt 0 ]; do
  case "$1" in
    --seconds) seconds="$2"; shift 2 ;;
    --runs) runs="$2"; shift 2 ;;
    --size) size="$2"; shift 2 ;;
    --domain) domain="$2"; shift 2 ;;
    --keep) keep="$2"; shift 2 ;;
    -h|--help) sed -n '2,15p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "secure_latency.sh: unknown option $1 (see --help)" >&2; exit 2 ;;
  esac
done
[[ "$seconds" =~ ^[0-9]+$ && "$seconds" -ge 4 ]] || { echo "secure_latency.sh: --seconds must be >= 4" >&2; exit 2; }
[[ "$runs" =~ ^[1-9][0-9]*$ ]] || { echo "secure_latency.sh: --runs must be a positive number" >&2; exit 2; }
command -v ddsperf >/dev/null || { echo "secure_latency.sh: ddsperf not found (package cyclonedds-tools)" >&2; exit 2; }

work="$(mktemp -d /tmp/datethin-secure-latency.XXXXXX)"
pong_pid=""
cleanup() {
  if [ -n "$pong_pid" ] && kill -0 "$pong_pid" 2>/dev/null; then kill "$pong_pid" 2>/dev/null || true; fi
  if [ -z "$keep" ]; then rm -rf "$work"; fi
}
trap cleanup EXIT

sec="${keep:-$work/security}"
printf 'ddsperf  DDSPerf*  DDSPerf*  *\n' > "$work/grants"
make_security() { bash "$root/deploy/security/make-security.sh" --table "$work/grants" --compose /dev/null --domains "$domain-$domain" "$@" >/dev/null; }
make_security "$sec/encrypt"
make_security --metadata-protection SIGN "$sec/sign"

loopback="file://$root/deploy/cyclonedds-loopback.xml"
modes=(plain secure secure-sign)
declare -A uri=([plain]="$loopback" [secure]="$loopback,file://$sec/encrypt/identities/ddsperf/security.xml"
                [secure-sign]="$loopback,file://$sec/sign/identities/ddsperf/security.xml")

median() { sort -g | awk '{v[NR]=$1} END {if (NR == 0) {print "nan"; exit} print (NR % 2) ? v[(NR+1)/2] : (v[NR/2] + v[NR/2+1]) / 2}'; }

# One run: prints "median_of_p50_us median_of_mean_us windows"
run() {
  local mode="$1" log="$work/$1-$2"
  CYCLONEDDS_URI="${uri[$mode]}" ddsperf -i "$domain" -D $((seconds + 3)) pong > "$log.pong" 2>&1 &
  pong_pid=$!
  CYCLONEDDS_URI="${uri[$mode]}" ddsperf -i "$domain" -D "$seconds" ping size "$size" > "$log.ping" 2>&1 || true
  wait "$pong_pid" 2>/dev/null || true
  pong_pid=""
  # Lines: [pid] T  peer size S mean Xus min Yus 50% Zus 90% ...
  awk '$3 ~ /:/ && $4 == "size" && $2 + 0 >= 2.5 {
         for (i = 5; i <= NF; i++) { if ($i == "mean") mean = $(i+1); if ($i == "50%") p50 = $(i+1) }
         sub(/us$/, "", mean); sub(/us$/, "", p50); print p50, mean }' "$log.ping" > "$log.windows"
  if [ ! -s "$log.windows" ]; then
    echo "secure_latency.sh: $mode run $2 measured nothing; ddsperf said:" >&2
    cat "$log.ping" "$log.pong" >&2
    exit 1
  fi
  echo "$(cut -d' ' -f1 "$log.windows" | median) $(cut -d' ' -f2 "$log.windows" | median) $(wc -l < "$log.windows")"
}

echo "ddsperf ping/pong, ${size}-byte samples, ${seconds} s per run, ${runs} runs each, domain ${domain}"
printf '%-12s %4s %12s %12s %8s\n' mode run "median_us" "mean_us" windows
declare -A p50s=() means=()
for r in $(seq 1 "$runs"); do
  for mode in "${modes[@]}"; do
    read -r p50 mean windows < <(run "$mode" "$r")
    printf '%-12s %4s %12s %12s %8s\n' "$mode" "$r" "$p50" "$mean" "$windows"
    p50s[$mode]+="$p50 "
    means[$mode]+="$mean "
  done
done
declare -A p50_of=() mean_of=()
for mode in "${modes[@]}"; do
  p50_of[$mode]=$(printf '%s\n' ${p50s[$mode]} | median)
  mean_of[$mode]=$(printf '%s\n' ${means[$mode]} | median)
  printf '%-12s median %s us, mean %s us\n' "$mode" "${p50_of[$mode]}" "${mean_of[$mode]}"
done
for mode in secure secure-sign; do
  awk -v m="$mode" -v sp="${p50_of[$mode]}" -v pp="${p50_of[plain]}" -v sm="${mean_of[$mode]}" -v pm="${mean_of[plain]}" 'BEGIN {
    printf "ratio %s/plain: median %.2fx, mean %.2fx (goal: at most 2.5x)\n", m, sp / pp, sm / pm }'
done
