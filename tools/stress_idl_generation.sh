#!/usr/bin/env bash
# @brief Regenerates every IDL type N times at ninja -j8 beside a busy loop on every core and
# counts the failures (the fastddsgen race the job pool prevents). Prints one JSON line.
# Usage: tools/stress_idl_generation.sh BUILD_DIR [N=50]
set -u
build=${1:?usage: stress_idl_generation.sh BUILD_DIR [N]}
runs=${2:-50}
root="$(cd "$(dirname "$0")/.." && pwd)"
outputs=$(cd "$build" && ninja -t targets all 2>/dev/null | sed -n 's#^\(idl/generated/evfuse/msg/[A-Za-z]*\.h\): CUSTOM_COMMAND$#\1#p')
[ -n "$outputs" ] || { echo "no generated IDL outputs in $build (configure it first)" >&2; exit 2; }
busy=()
for _ in $(seq "$(nproc)"); do (while :; do :; done) & busy+=($!); done
trap 'kill "${busy[@]}" 2>/dev/null' EXIT
failures=0
start=$(date +%s)
for i in $(seq "$runs"); do
  touch "$root/idl/Header.idl"
  # shellcheck disable=SC2086
  if ! ninja -C "$build" -j8 $outputs > "$build/stress_idl_$i.log" 2>&1; then
    failures=$((failures + 1))
    echo "run $i failed: $build/stress_idl_$i.log" >&2
  else
    rm -f "$build/stress_idl_$i.log"
  fi
done
echo "{\"runs\": $runs, \"failures\": $failures, \"seconds\": $(($(date +%s) - start))}"
[ "$failures" -eq 0 ]
