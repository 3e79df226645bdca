#!/usr/bin/env bash
# @brief Runs clang-tidy (.clang-tidy) over every project source in compile_commands.json of
# BUILD_DIR; prints the findings and exits 1 if there are any. Slow (minutes): not part of ctest.
# Usage: tests/lint/run_clang_tidy.sh BUILD_DIR
set -u
build=${1:?build dir with compile_commands.json}
root="$(cd "$(dirname "$0")/../.." && pwd)"
files=$(cd "$root" && git ls-files 'common/*.cpp' 'transport/*.cpp' 'services/*.cpp' 'tools/*.cpp' | grep -v '/fuzz/')
out=$(cd "$root" && printf '%s\n' $files | xargs -P "$(nproc)" -n 4 clang-tidy -p "$build" --quiet 2>/dev/null |
      grep -E '^/.*(warning|error):' | grep -v '^/usr/' | sort -u)
if [ -n "$out" ]; then echo "$out"; echo "$(echo "$out" | wc -l) clang-tidy findings"; exit 1; fi
echo "clang-tidy: no findings in $(echo "$files" | wc -w) files"
