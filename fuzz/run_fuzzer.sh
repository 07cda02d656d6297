#!/usr/bin/env bash
# run_fuzzer.sh BINARY CORPUS_DIR SECONDS [DICT] [extra libFuzzer flags...]
# Runs one libFuzzer target for SECONDS from a temporary copy of CORPUS_DIR (the committed seeds are
# never modified). Exits non-zero on a crash, sanitizer report, leak, timeout or out-of-memory; the
# offending input is kept under $FUZZ_ARTIFACT_DIR/<target>/ (default: beside the binary) for a
# regression test.
set -euo pipefail
if [ $# -lt 3 ] || [ "$1" = "--help" ]; then
  echo "usage: $0 BINARY CORPUS_DIR SECONDS [DICT] [libFuzzer flags...]" >&2
  exit 2
fi
bin=$1 corpus=$2 seconds=$3
shift 3
dict=""
if [ $# -gt 0 ] && [ -f "$1" ]; then dict=$1; shift; fi
name=$(basename "$bin")
artifacts=${FUZZ_ARTIFACT_DIR:-$(dirname "$bin")/fuzz-artifacts}/$name
work=$(mktemp -d "${TMPDIR:-/tmp}/datethin-$name.XXXXXX")
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/corpus" "$artifacts"
cp -r "$corpus"/. "$work/corpus/"
args=(-max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=65536 -print_final_stats=1 -print_funcs=0
      -artifact_prefix="$artifacts/")
if [ -n "$dict" ]; then args+=(-dict="$dict"); fi
echo "$name: ${seconds}s from $(ls "$corpus" | wc -l) seeds ($corpus)"
# The harness's own temporary files go under $work as well.
TMPDIR="$work" "$bin" "${args[@]}" "$@" "$work/corpus"
