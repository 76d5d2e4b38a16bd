#!/usr/bin/env bash
# Format check: every tracked C++ file (*.h, *.cpp) is as clang-format-14 formats it with the root .clang-format.
# Usage: tools/check_format.sh [REPO_ROOT]     (exit 0 clean, 1 unformatted files, 2 setup problem)
# Fix: git ls-files '*.h' '*.cpp' | xargs clang-format-14 -i
set -euo pipefail

root=$(cd "${1:-$(dirname "$0")/..}" && pwd)
clang_format=${CLANG_FORMAT:-clang-format-14}  # Debian 12: apt-get install clang-format-14
if ! command -v "$clang_format" >/dev/null; then
  echo "check_format: $clang_format not found (Debian 12 package clang-format-14)" >&2
  exit 2
fi
if [[ ! -f "$root/.clang-format" ]]; then
  echo "check_format: no .clang-format in $root" >&2
  exit 2
fi
cd "$root"
if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  mapfile -d '' files < <(git ls-files -z -- '*.h' '*.cpp')
else
  mapfile -d '' files < <(find . -path ./.git -prune -o \( -path './build*' -o -path ./out \) -prune -o \
    -type f \( -name '*.h' -o -name '*.cpp' \) -print0 | sort -z)
fi
if [[ ${#files[@]} -eq 0 ]]; then
  echo "check_format: no C++ files under $root" >&2
  exit 2
fi
log=$(mktemp)
trap 'rm -f "$log"' EXIT
# --dry-run --Werror prints a diagnostic per needed change and fails; -style=file picks the root .clang-format
if ! printf '%s\0' "${files[@]}" | xargs -0 "$clang_format" --dry-run --Werror -style=file 2>"$log"; then
  grep -E '^[^ ].*: error:' "$log" | cut -d: -f1 | sort | uniq -c | sort -rn | awk '{printf "  %5d  %s\n", $1, $2}'
  changes=$(grep -c ': error:' "$log" || true)
  echo "check_format: ${#files[@]} files, $changes changes needed (fix: git ls-files '*.h' '*.cpp' | xargs $clang_format -i)"
  exit 1
fi
echo "check_format: ${#files[@]} files, formatted"
