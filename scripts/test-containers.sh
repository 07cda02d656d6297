#!/usr/bin/env bash
# The containers suite (label containers): the whole chain as containers through
# deploy/docker-compose.yml, podman's Docker API socket and docker-compose (docs/deployment.md).
# Installs the container tools (deploy/install-deps.sh --containers), builds the six services and
# datethin-report, then runs the test: the base image is made once and cached, the runtime image
# takes the built programs. Needs root; without it the test is reported as skipped.
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/install-deps.sh
bash deploy/install-deps.sh --containers
cmake --preset ci
cmake --build --preset ci -j "$(nproc)" --target recorder bunch-generator sensor-fusion meta-mapper tdmp-planner \
  arm-sim datethin-report
ctest --preset ci -L containers
