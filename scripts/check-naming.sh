#!/usr/bin/env bash
# The naming check of .ci/run: clang-tidy-14's readability-identifier-naming (.clang-tidy) on the
# C++ files a change touches, with the compile commands of a file-by-file configuration in
# build-tidy/ (the unity build's commands name batches, not files).
#
#   scripts/check-naming.sh                 the files changed since .ci/naming-base (the last commit
#                                           whose whole tree was checked clean), else since HEAD~1
#   scripts/check-naming.sh --base REV      the files changed since REV
#   scripts/check-naming.sh FILE...         these files
# The whole tree takes about ten minutes here: bench/naming/check-tree.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
base=HEAD~1
if [ -s .ci/naming-base ]; then base=$(tr -d '[:space:]' < .ci/naming-base); fi
files=()
while [ $# -gt 0 ]; do
  case "$1" in
    --base) base=${2:?--base needs a revision}; shift 2 ;;
    -h|--help) sed -n '2,10p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    -*) echo "check-naming: unknown option '$1' (try --help)" >&2; exit 2 ;;
    *) files+=("$1"); shift ;;
  esac
done
command -v clang-tidy-14 >/dev/null || { echo "check-naming: clang-tidy-14 missing (deploy/install-deps.sh)" >&2; exit 1; }
if [ ${#files[@]} -eq 0 ]; then
  if ! git rev-parse -q --verify "$base^{commit}" >/dev/null; then
    echo "check-naming: no revision '$base' to compare with; nothing to check"
    exit 0
  fi
  mapfile -t files < <(git diff --name-only --diff-filter=d "$base" -- '*.cpp' '*.hpp')
fi
if [ ${#files[@]} -eq 0 ]; then
  echo "check-naming: no C++ file changed since $base"
  exit 0
fi
# Configured every time (a few seconds) so new files have their commands; the generated sources
# only are built, not the project.
cmake -S . -B build-tidy -G Ninja -DCMAKE_UNITY_BUILD=OFF -DCMAKE_BUILD_TYPE=Debug >/dev/null
cmake --build build-tidy --target datethin_idl >/dev/null
jobs=$(nproc)
echo "check-naming: ${#files[@]} files, $jobs at a time"
log=$(mktemp)
trap 'rm -f "$log"' EXIT
# clang-tidy exits non-zero for a file clang 14 cannot compile either (e.g. _Float16 in a test);
# only the naming diagnostics decide.
printf '%s\n' "${files[@]}" | xargs -P "$jobs" -n 1 clang-tidy-14 -p build-tidy --quiet >"$log" 2>/dev/null || true
if grep -q "readability-identifier-naming" "$log"; then
  grep "readability-identifier-naming" "$log" | sort -u >&2
  echo "check-naming: names above break .clang-tidy's dialect" >&2
  exit 1
fi
if grep -q "clang-diagnostic-error" "$log"; then
  echo "check-naming: note: clang 14 could not compile all of:" >&2
  grep "clang-diagnostic-error" "$log" | sort -u | sed 's/^/  /' >&2
fi
echo "check-naming: ${#files[@]} files follow .clang-tidy's naming"
