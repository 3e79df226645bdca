#!/usr/bin/env bash
# @brief Every fastddsgen step of the Ninja build runs in the job pool evfuse_fastddsgen of depth
# 1 (parallel runs race on the included Header.idl). Reads BUILD_DIR's Ninja files.
set -u
build=${1:?build dir}
[ -f "$build/build.ninja" ] || { echo "no $build/build.ninja (not a Ninja build): nothing to check"; exit 0; }
if ! grep -A1 -h '^pool evfuse_fastddsgen$' "$build/build.ninja" "$build"/CMakeFiles/*.ninja 2>/dev/null |
     grep -q 'depth = 1'; then
  echo "no Ninja pool evfuse_fastddsgen of depth 1"
  exit 1
fi
# Each fastddsgen edge: a "DESC = fastddsgen X.idl" line; its pool line follows within the edge.
total=$(grep -c '^  DESC = fastddsgen .*\.idl$' "$build/build.ninja")
pooled=$(awk '/^  DESC = fastddsgen .*\.idl$/{e=1; next} e && /^  pool = evfuse_fastddsgen$/{n++; e=0}
              /^$/{e=0} END{print n+0}' "$build/build.ninja")
if [ "$total" -eq 0 ] || [ "$pooled" -ne "$total" ]; then
  echo "fastddsgen steps in the pool: $pooled of $total"
  exit 1
fi
echo "all $total fastddsgen steps run in pool evfuse_fastddsgen (depth 1)"
