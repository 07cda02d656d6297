#!/usr/bin/env bash
# The browser suite (label browser): the live page in Debian's headless Chromium during a short
# main job (tests/browser/live_page_test.sh). Installs Chromium when it is missing.
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/install-deps.sh
bash deploy/install-deps.sh --browser
cmake --preset ci
cmake --build --preset ci -j "$(nproc)" --target recorder sensor-fusion meta-mapper tdmp-planner \
  arm-sim bunch-generator datethin-launch datethin-report datethin-bridge
ctest --preset ci -L browser --output-on-failure
