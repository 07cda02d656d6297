#!/usr/bin/env bash
# The naming check over every C++ source of the tree (about ten minutes on two cores), where
# .ci/run checks only the files a change touches (scripts/check-naming.sh). Prints each distinct
# violation once and exits non-zero if there is any; when clean, `git rev-parse HEAD >
# .ci/naming-base` (committed) lets .ci/run check only what changes after it.
set -euo pipefail
cd "$(dirname "$0")/../.."
mapfile -t files < <(git ls-files '*.cpp')
exec scripts/check-naming.sh "${files[@]}"
