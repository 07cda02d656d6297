#!/usr/bin/env bash
# Writes a Cyclone DDS config for one host of a multi-host deployment from
# deploy/cyclonedds-unicast.xml.in: this host's interface address and the unicast peers.
set -euo pipefail

TEMPLATE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/cyclonedds-unicast.xml.in"
ADDRESS=""
PEERS=()
MAX_PARTICIPANTS=20
OUT=""
usage() {
  cat <<USAGE
Usage: deploy/make-unicast-config.sh --address IP --peer IP [--peer IP ...] [--max-participants N] [--out FILE]

Prints (or writes to FILE) the Cyclone DDS config of one host: DDS binds to the interface with
address IP, multicast is off, discovery goes by unicast to every --peer (list every host that runs
services, this one included). Point the services at it with CYCLONEDDS_URI=file:///abs/FILE.
  --address IP            this host's address on the robot's network
  --peer IP               a host running services (repeatable; this host's own address too)
  --max-participants N    DDS participants probed per peer: at least the most processes on one host (default $MAX_PARTICIPANTS)
  --out FILE              write here instead of stdout
  -h, --help              this text
USAGE
}
die() { echo "make-unicast-config.sh: $*" >&2; exit 2; }
ipv4='^([0-9]{1,3}\.){3}[0-9]{1,3}$'
while [ $# -gt 0 ]; do
  case "$1" in
    --address) ADDRESS="${2:?--address needs an IP}"; shift 2 ;;
    --peer) PEERS+=("${2:?--peer needs an IP}"); shift 2 ;;
    --max-participants) MAX_PARTICIPANTS="${2:?--max-participants needs a number}"; shift 2 ;;
    --out) OUT="${2:?--out needs a file}"; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    *) usage >&2; die "unknown option '$1'" ;;
  esac
done
[[ "$ADDRESS" =~ $ipv4 ]] || die "--address must be an IPv4 address, got '$ADDRESS'"
[ ${#PEERS[@]} -ge 1 ] || die "give at least one --peer (every host running services, this one included)"
for p in "${PEERS[@]}"; do [[ "$p" =~ $ipv4 ]] || die "--peer must be an IPv4 address, got '$p'"; done
[[ "$MAX_PARTICIPANTS" =~ ^[0-9]+$ && "$MAX_PARTICIPANTS" -ge 1 && "$MAX_PARTICIPANTS" -le 120 ]] ||
  die "--max-participants must be 1..120, got '$MAX_PARTICIPANTS'"
[ -f "$TEMPLATE" ] || die "template $TEMPLATE is missing"

peers=""
for p in "${PEERS[@]}"; do peers+="        <Peer address=\"$p\"/>"$'\n'; done
peers="${peers%$'\n'}"
text="$(cat "$TEMPLATE")"
text="${text//@ADDRESS@/$ADDRESS}"
text="${text//@MAX_PARTICIPANTS@/$MAX_PARTICIPANTS}"
text="${text//@PEERS@/$peers}"
if [ -n "$OUT" ]; then printf '%s\n' "$text" >"$OUT"; else printf '%s\n' "$text"; fi
