#!/usr/bin/env bash
# The fuzz label: configures the fuzz preset (clang 14, libFuzzer + ASan + UBSan, build-fuzz/),
# builds the libraries and the fuzz targets only, and runs each target for DATETHIN_FUZZ_SECONDS
# (default 20) from a copy of its seed corpus (fuzz/corpus/<target>/). Any crash, sanitizer report,
# leak, timeout or out-of-memory fails the run; the input is kept under build-fuzz/fuzz-artifacts/.
set -euo pipefail
if [ "${1:-}" = "--help" ]; then
  sed -n 2,6p "$0" | sed 's/^# \{0,1\}//'
  exit 0
fi
exec bash "$(dirname "$0")/run-preset.sh" fuzz -DDATETHIN_FUZZ_SECONDS="${DATETHIN_FUZZ_SECONDS:-15}"
