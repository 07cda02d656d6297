#!/usr/bin/env bash
# The long fuzz run: every fuzz target for SECONDS each (default 600), from its seed corpus plus
# what earlier long runs kept in build-fuzz/fuzz-corpus/<target>/ (a growing, uncommitted corpus),
# with -jobs=JOBS parallel workers (default 1: the machine is shared). Builds the fuzz preset first.
#   bench/fuzz/run_long.sh [SECONDS] [JOBS] [TARGET...]
# Crashes land in build-fuzz/fuzz-artifacts/<target>/; turn each into a unit regression test in the
# owning room (tests/unit/<room>/) and fix the library, then add the input to fuzz/corpus/<target>/.
set -euo pipefail
cd "$(dirname "$0")/../.."
if [ "${1:-}" = "--help" ]; then
  sed -n 2,7p "$0" | sed 's/^# \{0,1\}//'
  exit 0
fi
seconds=${1:-600}
jobs=${2:-1}
shift $(( $# > 2 ? 2 : $# ))
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  targets=(frame_perception json_config model_file json_sample recording_file typical_trajectory)
fi
cmake --preset fuzz >/dev/null
cmake --build --preset fuzz -j "$(nproc)"
status=0
for t in "${targets[@]}"; do
  corpus=build-fuzz/fuzz-corpus/$t
  mkdir -p "$corpus" "build-fuzz/fuzz-artifacts/fuzz_$t"
  cp -n fuzz/corpus/"$t"/* "$corpus"/ 2>/dev/null || true
  dict=()
  case $t in
    json_config|json_sample) dict=(-dict=fuzz/json.dict) ;;
    model_file) dict=(-dict=fuzz/model.dict) ;;
  esac
  echo "== $t: ${seconds}s, $jobs job(s), corpus $corpus ($(ls "$corpus" | wc -l) inputs)"
  start=$(date +%s)
  scratch=$(mktemp -d)
  # -fork keeps going after a crash and collects every distinct one.
  if ! TMPDIR=$scratch build-fuzz/bin/fuzz_"$t" "${dict[@]}" -max_total_time="$seconds" -timeout=10 \
      -rss_limit_mb=2048 -max_len=65536 -print_final_stats=1 -fork="$jobs" -ignore_crashes=1 \
      -artifact_prefix="build-fuzz/fuzz-artifacts/fuzz_$t/" "$corpus"; then
    status=1
  fi
  rm -rf "$scratch"
  found=$(find "build-fuzz/fuzz-artifacts/fuzz_$t" -type f -newermt "@$start" | wc -l)
  echo "== $t: $(( $(date +%s) - start ))s, corpus now $(ls "$corpus" | wc -l) inputs, $found new artifact(s)"
  if [ "$found" -gt 0 ]; then status=1; fi
done
exit $status
