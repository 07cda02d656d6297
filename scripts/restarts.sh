#!/usr/bin/env bash
# The restarts of a launcher run, from its log (datethin-launch's "launcher |" lines): one line per
# service that was restarted, how many times and how each run before a restart ended, or "none".
# scripts/run.sh prints it in the main job's summary.
#
#   scripts/restarts.sh STACK_LOG
set -euo pipefail
[ $# -eq 1 ] && [ -f "$1" ] || { echo "usage: scripts/restarts.sh STACK_LOG" >&2; exit 2; }
awk '
  /^launcher +\| / {
    line = $0
    sub(/^launcher +\| /, "", line)
    if (match(line, / (killed by signal [0-9]+|exited with code [0-9]+)$/)) {
      ended[substr(line, 1, RSTART - 1)] = substr(line, RSTART + 1)
    } else if (line ~ /^restarting /) {
      split(line, w, " ")
      name = w[2]
      if (!(name in count)) order[++n] = name
      count[name]++
      how[name] = how[name] (count[name] > 1 ? ", " : "") ended[name]
    } else if (line ~ / gave up after /) {
      split(line, w, " ")
      gave_up[w[1]] = 1
    }
  }
  END {
    if (n == 0) { print "none"; exit }
    for (i = 1; i <= n; i++) {
      s = order[i]
      printf "%s %d time%s (%s)%s\n", s, count[s], (count[s] > 1 ? "s" : ""), how[s],
             (s in gave_up) ? ", then gave up" : ""
    }
  }' "$1"
