#!/usr/bin/env bash
# @brief Include layering: Fast DDS, the generated IDL types and camera SDKs stay out of common/
# and tools/; common/ never includes the transport or the services; the IDL types appear in
# services/ only inside services/wire/ (every conversion and IDL field access lives there); no
# algorithm header of common/ includes yaml-cpp (YAML readers live in each library's config.hpp
# and config.cpp, and in common/config).
set -u
root=${1:?source root}
cd "$root"
status=0

report() {
  if [ -n "$2" ]; then
    echo "$1:"
    echo "$2"
    status=1
  fi
}

src=(--include='*.cpp' --include='*.hpp' --include='*.h')

report "transport or SDK includes outside transport/dds and services/" \
  "$(grep -rnE '#include\s*[<"](fastdds/|fastrtps/|fastcdr/|evfuse/msg/|arv\.h|metavision/)' \
       common tools "${src[@]}")"

report "common/ includes the transport or the service runtime" \
  "$(grep -rnE '#include\s*"evfuse/(service|dds|wire)/' common "${src[@]}")"

report "IDL types used in services/ outside services/wire/ (convert with evfuse/wire/*)" \
  "$(grep -rnE '#include\s*"evfuse/msg/|\bmsg::|EVFUSE_(ENCODING|SOURCE|CALIB_STATUS)_|EVFUSE_[A-Z_]*(CAPACITY|MAX_[A-Z]*)\b' \
       services "${src[@]}" | grep -v '^services/wire/')"

report "yaml-cpp in an algorithm header of common/ (put YAML readers in the library's config.hpp)" \
  "$(grep -rnE '#include\s*[<"](yaml-cpp/|evfuse/config/document\.hpp)' common/*/include \
       "${src[@]}" | grep -vE '^common/config/|/config\.hpp:')"

if [ "$status" -eq 0 ]; then echo "include layering OK"; fi
exit "$status"
