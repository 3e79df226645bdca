#!/usr/bin/env bash
# @brief Every service has its YAML defaults, a systemd unit, and a place in evfuse.target. A
# service with one process per input (a template unit evfuse-NAME@.service, instance = %i) has
# deploy/config/NAME_<instance>.yaml files instead, and evfuse.target wants each instance. A
# service folder is one with a main.cpp (services/playback is a library); a unit with the line
# "# evfuse: optional" (the recorder) is started on its own, not by evfuse.target.
set -u
root=${1:?usage: check_deploy.sh SOURCE_DIR}
status=0
for dir in "$root"/services/*/; do
  name=$(basename "$dir")
  [ "$name" = runtime ] && continue
  [ -f "$dir/CMakeLists.txt" ] && [ -f "$dir/main.cpp" ] || continue
  unit="evfuse-${name//_/-}.service"
  template="evfuse-${name//_/-}@.service"
  if [ -f "$root/deploy/systemd/$template.in" ]; then
    found=0
    for cfg in "$root/deploy/config/${name}"_*.yaml; do
      [ -f "$cfg" ] || continue
      found=1
      instance=$(basename "$cfg" .yaml)
      instance=${instance#"${name}_"}
      grep -q "^Wants=evfuse-${name//_/-}@$instance.service\$" "$root/deploy/systemd/evfuse.target" ||
        { echo "evfuse.target does not want evfuse-${name//_/-}@$instance.service"; status=1; }
    done
    [ $found -eq 1 ] || { echo "missing deploy/config/${name}_<instance>.yaml"; status=1; }
    continue
  fi
  [ -f "$root/deploy/config/$name.yaml" ] || { echo "missing deploy/config/$name.yaml"; status=1; }
  [ -f "$root/deploy/systemd/$unit.in" ] || { echo "missing deploy/systemd/$unit.in"; status=1; }
  grep -q "^# evfuse: optional" "$root/deploy/systemd/$unit.in" 2>/dev/null && continue
  grep -q "^Wants=$unit\$" "$root/deploy/systemd/evfuse.target" ||
    { echo "evfuse.target does not want $unit"; status=1; }
done
[ $status -eq 0 ] && echo "deploy files complete"
exit $status
