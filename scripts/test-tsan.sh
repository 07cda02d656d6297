#!/usr/bin/env bash
# The tsan label: the project's own threaded code under ThreadSanitizer (gcc, build-tsan/). Only
# DDS-free libraries and the unit tests that run threads (label `tsan`) are built: Debian's Cyclone
# DDS is not instrumented, and TSan reports through uninstrumented synchronisation are noise.
set -euo pipefail
if [ "${1:-}" = "--help" ]; then
  sed -n 2,4p "$0" | sed 's/^# \{0,1\}//'
  exit 0
fi
# halt_on_error: the first race fails its test; second_deadlock_stack for lock-order reports.
export TSAN_OPTIONS="${TSAN_OPTIONS:-halt_on_error=1:second_deadlock_stack=1}"
exec bash "$(dirname "$0")/run-preset.sh" tsan
