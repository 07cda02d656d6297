#!/usr/bin/env bash
# Installs every Debian package the project needs. Idempotent: packages already present are
# skipped, and apt is only asked when something is missing.
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config git
  cyclonedds-dev cyclonedds-tools        # DDS C API, idlc, ddsperf
  libeigen3-dev                          # linear algebra (motion, learning, robot)
  libopencv-dev                          # rendering and perception
  nlohmann-json3-dev                     # JSON configs, sample <-> JSON, model headers
  libgtest-dev libgmock-dev              # unit and topic-level tests
  libsqlite3-dev sqlite3                 # recorder storage (embedded, WAL)
  libcli11-dev                           # command lines with --help
  libspdlog-dev                          # structured logs on stderr
  libyaml-cpp-dev                        # the launcher reads deploy/docker-compose.yml
  libbenchmark-dev                       # bench/
  gnuplot-nox                            # plots: meta-mapper analyze (PCA/LLE), bench/throwing figure 14, the main job report
  iproute2 procps                        # netns tests, process inspection
  openssl                                # deploy/security/make-security.sh: CA, identities, signed policies
  clang-14 libclang-rt-14-dev            # fuzz preset: clang 14 and libFuzzer (scripts/test-fuzz.sh)
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "install-deps: done"
