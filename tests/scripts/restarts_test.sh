#!/usr/bin/env bash
# scripts/restarts.sh against launcher logs written as datethin-launch writes them (label unit).
set -euo pipefail
SRC=$1
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
fail() { echo "restarts_test: $*" >&2; exit 1; }

cat >"$WORK/restarted.log" <<'LOG'
launcher        | started arm-sim (pid 5): /x/arm-sim
arm-sim         | ts=2026-12-25T10:00:00Z level=info msg="restarting" note="a service's own line"
launcher        | arm-sim killed by signal 9
launcher        | restarting arm-sim in 500 ms (restart 1 of 3)
launcher        | recorder exited with code 1
launcher        | restarting recorder in 500 ms (restart 1 of 3)
launcher        | arm-sim exited with code 70
launcher        | restarting arm-sim in 1000 ms (restart 2 of 3)
launcher        | recorder exited with code 1
launcher        | recorder gave up after 1 restarts
launcher        | bunch-generator exited with code 0
LOG
got=$(bash "$SRC/scripts/restarts.sh" "$WORK/restarted.log")
want=$'arm-sim 2 times (killed by signal 9, exited with code 70)\nrecorder 1 time (exited with code 1), then gave up'
[ "$got" = "$want" ] || fail "got [$got], want [$want]"

printf 'launcher        | started recorder (pid 4): /x/recorder\nlauncher        | recorder exited with code 0\n' >"$WORK/clean.log"
[ "$(bash "$SRC/scripts/restarts.sh" "$WORK/clean.log")" = none ] || fail "a run without restarts is not 'none'"

set +e
bash "$SRC/scripts/restarts.sh" "$WORK/missing.log" 2>/dev/null
[ $? -eq 2 ] || fail "a missing log is not a usage error"
echo "restarts_test: passed"
