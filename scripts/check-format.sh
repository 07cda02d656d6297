#!/usr/bin/env bash
# The layout check of .ci/run: every tracked C++ file as .clang-format lays it out (clang-format-14,
# installed by deploy/install-deps.sh). `--fix` rewrites the files instead of failing.
set -euo pipefail
cd "$(dirname "$0")/.."
case "${1:-}" in
  "") mode=(--dry-run --Werror) ;;
  --fix) mode=(-i) ;;
  -h|--help) sed -n '2,3p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
  *) echo "check-format: unknown option '$1' (try --help)" >&2; exit 2 ;;
esac
command -v clang-format-14 >/dev/null || { echo "check-format: clang-format-14 missing (deploy/install-deps.sh)" >&2; exit 1; }
mapfile -t files < <(git ls-files '*.cpp' '*.hpp' '*.h' '*.cc')
if ! clang-format-14 "${mode[@]}" "${files[@]}"; then
  echo "check-format: files above differ from .clang-format; run scripts/check-format.sh --fix" >&2
  exit 1
fi
echo "check-format: ${#files[@]} files follow .clang-format"
