#!/usr/bin/env bash
# The fault suite (label faults): the six services through the launcher on loopback, one of them
# killed with SIGKILL in the middle of a batch and restarted by its restart policy, one test per
# service; every bunch must still end in exactly one TaskOutcome (docs/services.md, Faults and restarts).
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/install-deps.sh
cmake --preset ci
cmake --build --preset ci -j "$(nproc)" --target fault_tests
ctest --preset ci -L faults
