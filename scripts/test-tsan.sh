#!/usr/bin/env bash
# The tsan label: the project's own threaded code under ThreadSanitizer (gcc, build-tsan/). Only
# DDS-free libraries and the unit tests that run threads (label `tsan`) are built: Debian's Cyclone
# DDS is not instrumented, and TSan reports through uninstrumented synchronisation are noise.
set -euo pipefail
if [ "${1:-}" = "--help" ]; then
  sed -n 2,4p "$0" | sed 's/^# \{0,1\}//'
  exit 0
fi
# TSAN_OPTIONS come from the test preset (halt on the first report, tests/tsan.supp).
exec bash "$(dirname "$0")/run-preset.sh" tsan
