#!/usr/bin/env bash
# @brief Installs every Debian 12 package that evfuse's build, tests and demo need. Idempotent.
# With --train also what training the demo detectors needs (tools/train_detector.py: python3-torch,
# python3-opencv; tests never train).
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config git ca-certificates ccache
  clang clang-format clang-tidy libclang-rt-14-dev python3 python3-numpy
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools default-jre-headless
  libyaml-cpp-dev libcli11-dev libspdlog-dev libfmt-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev libsystemd-dev
  libopencv-dev libeigen3-dev libzstd-dev opencv-doc libnanoflann-dev
  libaravis-dev aravis-tools-cli libusb-1.0-0-dev
  python3-onnx python3-yaml
)
if [ "${1:-}" = "--train" ]; then
  PACKAGES+=(python3-torch python3-opencv)
elif [ -n "${1:-}" ]; then
  echo "install-deps: unknown option '$1' (expected nothing or --train)" >&2
  exit 2
fi

# Node.js runs the independent MCAP readers of the tests (npm ci in tests/mcap_check). A machine
# with its own Node.js (e.g. NodeSource's nodejs, which bundles npm and conflicts with Debian's
# npm package) keeps it; otherwise Debian's nodejs and npm are installed.
if ! command -v node > /dev/null || ! command -v npm > /dev/null; then
  PACKAGES+=(nodejs npm)
fi

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
APT_OPTS=(-o DPkg::Lock::Timeout=600 -y -q --no-install-recommends)
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get -o DPkg::Lock::Timeout=600 update -q
$SUDO apt-get "${APT_OPTS[@]}" install "${missing[@]}"
echo "install-deps: done"
