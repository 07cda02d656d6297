#!/usr/bin/env bash
# Builds the runtime image (deploy/runtime.Dockerfile) from programs already built: copies the
# services of deploy/docker-compose.yml from the bin folder into a build context with the DDS
# configs, lists the Debian packages of the shared libraries they ask for (ELF NEEDED, ldd, dpkg -S) and runs
# `podman build --network host` (apt-get inside the build reaches Debian's mirror). The apt layer
# is reused while the package list stays the same. Needs deploy/base-image.sh's base image.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BIN="$ROOT/build/bin"
IMAGE=localhost/datethin-runtime:latest
PROGRAMS=(recorder bunch-generator sensor-fusion meta-mapper tdmp-planner arm-sim)
usage() {
  cat <<USAGE
Usage: deploy/runtime-image.sh [--bin DIR] [--tag IMAGE]

Builds IMAGE (default $IMAGE) from the programs in DIR (default build/bin):
${PROGRAMS[*]}.
  --bin DIR     folder with the built programs
  --tag IMAGE   image name
  -h, --help    this text
USAGE
}
die() { echo "runtime-image.sh: $*" >&2; exit 2; }
while [ $# -gt 0 ]; do
  case "$1" in
    --bin) BIN="${2:?--bin needs a folder}"; shift 2 ;;
    --tag) IMAGE="${2:?--tag needs an image name}"; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    *) usage >&2; die "unknown option '$1'" ;;
  esac
done
command -v podman >/dev/null || die "podman is missing (deploy/install-deps.sh --containers)"
export CONTAINERS_CONF="${CONTAINERS_CONF:-$ROOT/deploy/podman-containers.conf}"
podman image exists localhost/debian:bookworm || die "no base image localhost/debian:bookworm (run deploy/base-image.sh)"
for p in "${PROGRAMS[@]}"; do [ -x "$BIN/$p" ] || die "$BIN/$p is missing (build it first)"; done

CONTEXT="$(mktemp -d /var/tmp/datethin-image.XXXXXX)"
trap 'rm -rf "$CONTEXT"' EXIT
mkdir -p "$CONTEXT/bin" "$CONTEXT/deploy"
for p in "${PROGRAMS[@]}"; do cp "$BIN/$p" "$CONTEXT/bin/"; done
cp "$ROOT"/deploy/*.xml "$CONTEXT/deploy/"
cp "$ROOT/deploy/runtime.Dockerfile" "$CONTEXT/Dockerfile"
# tdmp-planner reads its typical trajectories from the source tree it was built from (a path
# compiled in, overridable by config keys, docs/tdmp-planner.md): the image has them at that path.
MOTION_DATA="$(strings -n 8 "$BIN/tdmp-planner" | grep -m 1 '^/.*/common/motion/data$' || true)"
[ -n "$MOTION_DATA" ] || die "$BIN/tdmp-planner names no .../common/motion/data folder"
[ -f "$MOTION_DATA/thinning_approach.csv" ] || MOTION_DATA_SRC="$ROOT/common/motion/data"
# Staged under its full path (COPY motion-data/ /): podman's layer cache keys COPY on the source
# files, not on the destination, so a copy to an ARG path reused a layer of another build's path.
mkdir -p "$CONTEXT/motion-data$MOTION_DATA"
cp -r "${MOTION_DATA_SRC:-$MOTION_DATA}/." "$CONTEXT/motion-data$MOTION_DATA/"

# The packages of the shared libraries the programs ask for by name (ELF NEEDED); apt brings in
# what those depend on. One dpkg query for all of them (it is slow per path).
mapfile -t libs < <(for p in "${PROGRAMS[@]}"; do
  needed="$(readelf -d "$BIN/$p" | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p' | sort -u)"
  ldd "$BIN/$p" | awk -v needed="$needed" 'BEGIN { n = split(needed, a, "\n"); for (i = 1; i <= n; ++i) want[a[i]] = 1 }
    $2 == "=>" && ($1 in want) && $3 ~ /^\// { print $3 }'
done | sort -u)
[ ${#libs[@]} -gt 0 ] || die "found no shared libraries linked by the programs in $BIN"
candidates=()
for lib in "${libs[@]}"; do candidates+=("$lib" "$(readlink -f "$lib")" "/usr$lib" "${lib#/usr}"); done
declare -A owner=()
while IFS= read -r line; do
  path="${line##*: }"
  pkgs="${line%: *}"
  owner[$path]="${pkgs%%[:,]*}"
done < <(dpkg -S "${candidates[@]}" 2>/dev/null || true)
declare -A packages=()
for lib in "${libs[@]}"; do
  pkg=""
  for path in "$lib" "$(readlink -f "$lib")" "/usr$lib" "${lib#/usr}"; do
    if [ -n "${owner[$path]:-}" ]; then pkg="${owner[$path]}"; break; fi
  done
  [ -n "$pkg" ] || die "no Debian package owns $lib (linked by a program in $BIN)"
  packages[$pkg]=1
done
for base in libc6 libgcc-s1 libstdc++6 zlib1g; do unset "packages[$base]"; done
list="$(printf '%s\n' "${!packages[@]}" | sort | tr '\n' ' ')"
echo "runtime-image: ${#packages[@]} runtime packages: $list"

previous="$(podman image inspect --format '{{.Id}}' "$IMAGE" 2>/dev/null || true)"
podman build --network host --build-arg RUNTIME_PACKAGES="$list" -t "$IMAGE" "$CONTEXT"
# The image this one replaces, unless something else still uses it (no pile of old images).
if [ -n "$previous" ] && [ "$previous" != "$(podman image inspect --format '{{.Id}}' "$IMAGE")" ]; then
  podman rmi "$previous" >/dev/null 2>&1 || true
fi
echo "runtime-image: $IMAGE built"
