#!/usr/bin/env bash
# Format the C++ tree with .clang-format (clang-format-14, Debian's clang-format package).
#   scripts/format.sh          rewrite every tracked .cpp/.hpp in place
#   scripts/format.sh --check  list the files that differ and exit 1 if any does
set -euo pipefail
cd "$(dirname "$0")/.."
fmt="$(command -v clang-format-14 || command -v clang-format || true)"
[ -n "$fmt" ] || { echo "format.sh: clang-format not found (apt-get install clang-format)" >&2; exit 2; }
mapfile -t files < <(git ls-files '*.cpp' '*.hpp')
if [ "${1:-}" = "--check" ]; then
  # One clang-format per file, four at a time; each file that differs is printed.
  bad="$(printf '%s\0' "${files[@]}" |
    xargs -0 -P4 -I{} sh -c '"$0" --dry-run -Werror "$1" >/dev/null 2>&1 || echo "$1"' "$fmt" {})"
  [ -z "$bad" ] || { echo "$bad" | sort; exit 1; }
  exit 0
fi
"$fmt" -i "${files[@]}"
