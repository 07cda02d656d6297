#!/usr/bin/env bash
# run-preset.sh PRESET [cmake -D options...]: installs what is missing, configures PRESET (its own
# binary directory), builds its build preset's targets and runs its test preset. The shared body of
# scripts/test-fuzz.sh and scripts/test-tsan.sh; extra environment (ASAN_OPTIONS, ...) passes through.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ $# -lt 1 ] || [ "$1" = "--help" ]; then
  sed -n 2,4p "$0" | sed 's/^# \{0,1\}//'
  exit 2
fi
preset=$1
shift
bash deploy/install-deps.sh
cmake --preset "$preset" "$@"
cmake --build --preset "$preset" -j "$(nproc)"
ctest --preset "$preset"
