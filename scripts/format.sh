#!/usr/bin/env bash
# Formats every tracked C++ file with clang-format (.clang-format), or with --check lists the files
# that differ from it and exits 1.
set -euo pipefail
cd "$(dirname "$0")/.."
command -v clang-format >/dev/null || { echo "format.sh: clang-format not found (apt-get install clang-format)" >&2; exit 2; }
mapfile -t files < <(git ls-files '*.cpp' '*.hpp' '*.h')
if [[ "${1:-}" == "--check" ]]; then
  if ! clang-format --dry-run --Werror "${files[@]}" 2>/dev/null; then
    clang-format --dry-run "${files[@]}" 2>&1 | grep -oE '^[^:]+:[0-9]+:[0-9]+: (warning|error)' | cut -d: -f1 | sort -u | sed 's/^/not formatted: /' >&2
    echo "format.sh: run bash scripts/format.sh to format them" >&2
    exit 1
  fi
else
  clang-format -i "${files[@]}"
fi
