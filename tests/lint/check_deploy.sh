#!/usr/bin/env bash
# @brief Every service has its YAML defaults, a systemd unit, and a place in evfuse.target.
set -u
root=${1:?usage: check_deploy.sh SOURCE_DIR}
status=0
for dir in "$root"/services/*/; do
  name=$(basename "$dir")
  [ "$name" = runtime ] && continue
  [ -f "$dir/CMakeLists.txt" ] || continue
  unit="evfuse-${name//_/-}.service"
  [ -f "$root/deploy/config/$name.yaml" ] || { echo "missing deploy/config/$name.yaml"; status=1; }
  [ -f "$root/deploy/systemd/$unit.in" ] || { echo "missing deploy/systemd/$unit.in"; status=1; }
  grep -q "^Wants=$unit\$" "$root/deploy/systemd/evfuse.target" ||
    { echo "evfuse.target does not want $unit"; status=1; }
done
[ $status -eq 0 ] && echo "deploy files complete"
exit $status
