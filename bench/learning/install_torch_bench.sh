#!/usr/bin/env bash
# Benchmark extra (not a build dependency): Debian's PyTorch 1.13 for /usr/bin/python3 and Debian's
# threaded OpenBLAS, for bench/learning/torch_side_by_side.py. Idempotent; no build needs these.
#
# OpenBLAS is installed but NOT left as the system BLAS: installing libopenblas0-pthread makes it the
# default libblas.so.3/liblapack.so.3 (Debian alternatives), and then every program that links OpenCV
# (which links LAPACK) loads OpenBLAS's thread pool: measured here, recorder, sensor-fusion and
# bunch-generator then failed to stop cleanly on SIGINT in their topic tests (6 tests; all pass again
# with the reference BLAS). So the alternatives are set back to the reference BLAS/LAPACK, and
# torch_side_by_side.py points only its own process at OpenBLAS (LD_LIBRARY_PATH).
set -euo pipefail
PACKAGES=(python3-torch libopenblas0-pthread)
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
if [ ${#missing[@]} -gt 0 ]; then
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
  echo "install_torch_bench: installed ${missing[*]}"
else
  echo "install_torch_bench: ${PACKAGES[*]} present"
fi
ARCH_LIB=/usr/lib/x86_64-linux-gnu
for lib in blas lapack; do
  reference=$ARCH_LIB/$lib/lib$lib.so.3
  if [ -e "$reference" ]; then
    $SUDO update-alternatives --quiet --set "lib$lib.so.3-x86_64-linux-gnu" "$reference"
  fi
done
echo "install_torch_bench: system BLAS/LAPACK: $(readlink -f $ARCH_LIB/libblas.so.3), $(readlink -f $ARCH_LIB/liblapack.so.3)"
