#!/usr/bin/env bash
# The project's test command (README, CI): installs what is missing, builds with warnings as
# errors, runs the fast suites (unit, then topic-level). Extra labels: TEST_LABELS="unit|topic|slow".
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/install-deps.sh
cmake --preset ci
cmake --build --preset ci -j "$(nproc)"
ctest --preset ci -L "${TEST_LABELS:-unit|topic}"
