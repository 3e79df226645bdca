#!/usr/bin/env bash
# @brief Builds the evfuse_io fuzzers with clang in build-fuzz/, seeds each corpus from the real
# recordings (whole files and small slices), runs every fuzzer for DURATION_S seconds and exits
# non-zero if any of them crashed (crash-*/leak-*/timeout-* files land in build-fuzz/artifacts/).
# Usage: tests/fuzz/run.sh DURATION_S [FUZZER...]   (env: JOBS=2, EVFUSE_SHARED_DATA_DIR)
set -euo pipefail

duration="${1:?usage: tests/fuzz/run.sh DURATION_S [fuzzer...]}"
shift || true
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="${root}/build-fuzz"
data="${EVFUSE_SHARED_DATA_DIR:-${root}/../shared/data}/events"
all=(evt3 evt2 evt21 dat text header evt3_roundtrip openlabel mcap yolo)
fuzzers=("$@")
[[ $# -eq 0 ]] && fuzzers=("${all[@]}")

mkdir -p "${build}"
cmake -S "${root}" -B "${build}" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DEVFUSE_COMMON_ONLY=ON -DEVFUSE_BUILD_FUZZERS=ON -DCMAKE_CXX_COMPILER=clang++ \
  ${EVFUSE_FUZZ_CMAKE_ARGS:-} >"${build}/configure.log" 2>&1 ||
  { cat "${build}/configure.log"; exit 2; }
targets=()
for f in "${fuzzers[@]}"; do targets+=("fuzz_${f}"); done
cmake --build "${build}" -j "${JOBS:-2}" --target "${targets[@]}"

# Seeds: whole files, their first 4 KiB / 64 KiB, and unaligned 4 KiB slices from the middle.
seed() {  # seed CORPUS_DIR FILE...
  local dir="$1"; shift
  mkdir -p "${dir}"
  local f n size
  for f in "$@"; do
    [[ -f "${f}" ]] || continue
    n="$(basename "${f}")"
    size="$(stat -c %s "${f}")"
    head -c 4096 "${f}" >"${dir}/${n}.head4k"
    head -c 65536 "${f}" >"${dir}/${n}.head64k"
    if [[ "${size}" -le 65536 ]]; then cp "${f}" "${dir}/${n}.whole"; fi
    for off in 1001 $((size / 3 + 3)) $((size / 2 + 1)) $((size - 4095)); do
      if [[ "${off}" -le 0 || "${off}" -ge "${size}" ]]; then continue; fi
      dd if="${f}" of="${dir}/${n}.at${off}" bs=4096 skip="${off}" count=4096 \
        iflag=skip_bytes,count_bytes status=none
    done
  done
  return 0
}
mkdir -p "${build}/artifacts" "${build}/logs"
if [[ ! -d "${data}" ]]; then
  echo "note: ${data} missing; fuzzing from empty corpora" >&2
fi

status=0
summary=()
for f in "${fuzzers[@]}"; do
  corpus="${build}/corpus/${f}"
  case "${f}" in
    evt3 | evt3_roundtrip) seed "${corpus}" "${data}"/*.evt3.raw "${data}"/evt3_with_triggers_*.raw ;;
    evt2 | evt21) seed "${corpus}" "${data}"/*.evt2.raw ;;
    dat) seed "${corpus}" "${data}"/*.dat ;;
    header) seed "${corpus}" "${data}"/*.raw "${data}"/*.dat ;;
    openlabel) mkdir -p "${corpus}" && cp "${root}"/tests/unit/io/data/openlabel/*.json "${corpus}/" ;;
    mcap) mkdir -p "${corpus}" && cp "${root}"/tests/fuzz/seeds/mcap/*.mcap "${corpus}/" ;;
    yolo) mkdir -p "${corpus}"
          printf '2 0.5 0.25 0.1 0.2\n0 0.000001 1 1 0.5\n\n' >"${corpus}/seed.txt" ;;
    text) mkdir -p "${corpus}"
          printf '# geometry 640x480\nt,x,y,p\n10 1 2 1\n11,3,4,0\n' >"${corpus}/seed.txt" ;;
  esac
  log="${build}/logs/${f}.log"
  echo "== fuzz_${f}: ${duration}s"
  rc=0
  "${build}/tests/fuzz/fuzz_${f}" "${corpus}" -max_total_time="${duration}" -max_len=65536 \
    -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="${build}/artifacts/${f}-" >"${log}" 2>&1 || rc=$?
  execs="$(grep -o 'stat::number_of_executed_units: *[0-9]*' "${log}" | grep -o '[0-9]*$' || echo '?')"
  cov="$(grep -o 'cov: [0-9]*' "${log}" | tail -1 | grep -o '[0-9]*' || echo '?')"
  if [[ "${rc}" -ne 0 ]]; then
    status=1
    summary+=("fuzz_${f}: FAILED rc=${rc} execs=${execs} (see ${log}, ${build}/artifacts/${f}-*)")
    tail -40 "${log}"
  else
    summary+=("fuzz_${f}: ok execs=${execs} cov=${cov}")
  fi
done
printf '%s\n' "${summary[@]}"
exit "${status}"
