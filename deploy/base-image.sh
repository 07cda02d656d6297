#!/usr/bin/env bash
# Makes the local Debian 12 base image localhost/debian:bookworm without a registry:
# debootstrap (minbase) into a temporary folder, then `podman import`. Cached: does nothing when the
# image is already there (--rebuild makes it again). Needs root and deploy/install-deps.sh --containers.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
IMAGE=localhost/debian:bookworm
MIRROR="${DEBIAN_MIRROR:-http://deb.debian.org/debian}"
REBUILD=0
usage() {
  cat <<USAGE
Usage: deploy/base-image.sh [--rebuild] [--mirror URL]

Makes $IMAGE with debootstrap --variant=minbase bookworm and podman import, unless it exists.
  --rebuild     make it again even when it exists
  --mirror URL  Debian mirror for debootstrap (default \$DEBIAN_MIRROR or $MIRROR)
  -h, --help    this text
USAGE
}
while [ $# -gt 0 ]; do
  case "$1" in
    --rebuild) REBUILD=1; shift ;;
    --mirror) MIRROR="${2:?--mirror needs a URL}"; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    *) usage >&2; echo "base-image.sh: unknown option '$1'" >&2; exit 2 ;;
  esac
done
[ "$(id -u)" -eq 0 ] || { echo "base-image.sh: debootstrap needs root" >&2; exit 2; }
for tool in podman debootstrap; do
  command -v "$tool" >/dev/null || { echo "base-image.sh: $tool is missing (deploy/install-deps.sh --containers)" >&2; exit 2; }
done
export CONTAINERS_CONF="${CONTAINERS_CONF:-$ROOT/deploy/podman-containers.conf}"

if [ "$REBUILD" = 0 ] && podman image exists "$IMAGE"; then
  echo "base-image: $IMAGE present (cached)"
  exit 0
fi
ROOTFS="$(mktemp -d /var/tmp/datethin-rootfs.XXXXXX)"
trap 'rm -rf "$ROOTFS"' EXIT
echo "base-image: debootstrap --variant=minbase bookworm $ROOTFS ($MIRROR)"
debootstrap --variant=minbase bookworm "$ROOTFS" "$MIRROR" >"$ROOTFS.log" 2>&1 || {
  tail -n 20 "$ROOTFS.log" >&2
  echo "base-image.sh: debootstrap failed (full log $ROOTFS.log)" >&2
  exit 1
}
rm -f "$ROOTFS.log"
# apt inside later builds: no recommends, no documentation.
printf 'APT::Install-Recommends "false";\n' >"$ROOTFS/etc/apt/apt.conf.d/90datethin"
tar -C "$ROOTFS" -c . | podman import --change 'CMD ["/bin/bash"]' - "$IMAGE"
echo "base-image: $IMAGE made"
