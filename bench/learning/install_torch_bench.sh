#!/usr/bin/env bash
# Benchmark extra (not a build dependency): Debian's PyTorch 1.13 for /usr/bin/python3 and Debian's
# OpenBLAS with threads, as a user who cares about speed would install them, for
# bench/learning/torch_side_by_side.py. Idempotent; the project's build never needs these.
set -euo pipefail
PACKAGES=(python3-torch libopenblas0-pthread)
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then echo "install_torch_bench: ${PACKAGES[*]} present"; exit 0; fi
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "install_torch_bench: installed ${missing[*]}"
