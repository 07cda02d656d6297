#!/usr/bin/env bash
# Installs every Debian package the project needs. Idempotent: packages already present are
# skipped, and apt is only asked when something is missing.
#
#   deploy/install-deps.sh               build, test and run natively (the default)
#   deploy/install-deps.sh --containers  only the container tools (podman, runc, docker-compose,
#                                        debootstrap) for scripts/test-containers.sh; not in the default
#   deploy/install-deps.sh --browser     only headless Chromium, for the live page's browser test
#                                        (scripts/test-browser.sh); not in the default
set -euo pipefail

MODE=default
case "${1:-}" in
  "") ;;
  --containers) MODE=containers ;;
  --browser) MODE=browser ;;
  -h|--help)
    sed -n '2,9p' "$0" | sed 's/^# \{0,1\}//'
    exit 0 ;;
  *) echo "install-deps: unknown option '$1' (try --help)" >&2; exit 2 ;;
esac

PACKAGES=(
  build-essential cmake ninja-build pkg-config git
  cyclonedds-dev cyclonedds-tools        # DDS C API, idlc, ddsperf
  libeigen3-dev                          # linear algebra (motion, learning, robot)
  libopencv-dev                          # rendering and perception
  nlohmann-json3-dev                     # JSON configs, sample <-> JSON, model headers
  libgtest-dev libgmock-dev              # unit and topic-level tests
  libsqlite3-dev sqlite3                 # recorder storage (embedded)
  libzstd-dev liblz4-dev zlib1g-dev      # MCAP recordings: zstd/lz4 chunks, CRC-32 (common/mcap)
  libwebsocketpp-dev libasio-dev         # datethin-bridge: WebSocket server (header-only, standalone asio)
  libcli11-dev                           # command lines with --help
  libspdlog-dev                          # structured logs on stderr
  libyaml-cpp-dev                        # the launcher reads deploy/docker-compose.yml
  libbenchmark-dev                       # bench/
  gnuplot-nox                            # plots: datethin-learn analyze (PCA/LLE), bench/throwing figure 14, the main job report
  iproute2 procps                        # netns tests, process inspection
  openssl                                # deploy/security/make-security.sh: CA, identities, signed policies
  clang-14 libclang-rt-14-dev            # fuzz preset: clang 14 and libFuzzer (scripts/test-fuzz.sh)
  clang-format-14 clang-tidy-14          # the layout and naming checks (scripts/check-format.sh, check-naming.sh)
)
if [ "$MODE" = containers ]; then
  # docs/deployment.md: compose through podman's Docker API, a base image made with debootstrap.
  PACKAGES=(
    podman runc                            # the engine (runc: crun does not work on these machines)
    docker-compose                         # compose v1 client against podman's Docker API socket
    debootstrap                            # the local base image (no registry is reachable)
  )
fi
if [ "$MODE" = browser ]; then
  PACKAGES=(chromium)                      # driven by puppeteer-core (tests/node/live_page.mjs)
fi

# The third-party clients the tests hold our files against (tests/node/package.json, pinned by its
# package-lock.json): installed with `npm ci` when missing or when the lock file changed.
install_test_clients() {
  local dir
  dir="$(cd "$(dirname "$0")/.." && pwd)/tests/node"
  [ "$MODE" = default ] && [ -f "$dir/package-lock.json" ] || return 0
  if ! command -v npm > /dev/null; then
    echo "install-deps: npm not found: the MCAP reader tests need Node 20 and npm" >&2
    return 0
  fi
  if [ -f "$dir/node_modules/.package-lock.json" ] &&
     [ "$dir/node_modules/.package-lock.json" -nt "$dir/package-lock.json" ]; then
    return 0
  fi
  echo "install-deps: npm ci in tests/node"
  (cd "$dir" && npm ci --no-audit --no-fund --loglevel=error)
}

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages present ($MODE)"
  install_test_clients
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
install_test_clients
echo "install-deps: done"
