#!/usr/bin/env bash
# The slow suite: a Debug build with AddressSanitizer and UndefinedBehaviorSanitizer (build-asan/),
# running the unit and topic tests. Debian's Cyclone DDS is not instrumented; ASan and UBSan work
# across it (ThreadSanitizer would not).
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/install-deps.sh
cmake --preset asan
cmake --build --preset asan -j "$(nproc)"
# Leak checking stays on; Cyclone's global state is freed at exit.
ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}" UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}" \
  ctest --preset asan -L "${TEST_LABELS:-unit|topic}"
