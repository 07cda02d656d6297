#!/usr/bin/env bash
# The network-namespace suite (label netns): the whole chain with the six services on three
# namespaces joined by veth pairs to a bridge, unicast DDS peers only (tests/netns, docs/deployment.md).
# Needs root and iproute2; without them the test says why and is reported as skipped.
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/install-deps.sh
cmake --preset ci
cmake --build --preset ci -j "$(nproc)" --target netns_tests
ctest --preset ci -L netns
