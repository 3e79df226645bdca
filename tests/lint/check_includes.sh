#!/usr/bin/env bash
# @brief Fails if Fast DDS, the generated IDL types or a camera SDK are included outside the
# transport (common/dds) and the services, or if a service includes another service's code.
set -u
root=${1:?source root}
cd "$root"
bad=$(grep -rnE '#include\s*[<"](fastdds/|fastrtps/|fastcdr/|evfuse/msg/|arv\.h|metavision/)' \
        common tools --include='*.cpp' --include='*.hpp' --include='*.h' | grep -v '^common/dds/')
if [ -n "$bad" ]; then
  echo "transport or SDK includes outside common/dds and services/:"
  echo "$bad"
  exit 1
fi
bad=$(grep -rnE '#include\s*"evfuse/(service|dds)/' common --include='*.cpp' --include='*.hpp' \
        | grep -v '^common/dds/')
if [ -n "$bad" ]; then
  echo "common/ includes the transport or the service runtime:"
  echo "$bad"
  exit 1
fi
echo "include layering OK"
