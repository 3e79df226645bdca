#!/usr/bin/env bash
# @brief Fails if a C++ source of the project is not clang-formatted (.clang-format).
set -u
root=${1:?source root}
cd "$root"
files=$(git ls-files --cached --others --exclude-standard -- '*.cpp' '*.hpp' '*.h' 2>/dev/null)
[ -n "$files" ] || files=$(find common services tools tests -name '*.cpp' -o -name '*.hpp')
# shellcheck disable=SC2086
out=$(clang-format --dry-run -Werror $files 2>&1)
if [ -n "$out" ]; then
  echo "$out" | grep 'error:' | cut -d: -f1 | sort -u | sed 's/^/not formatted: /'
  exit 1
fi
echo "$(echo "$files" | wc -l) files formatted"
