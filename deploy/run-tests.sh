#!/usr/bin/env bash
# @brief Sets up a fresh Debian 12 machine and runs every evfuse test: installs the packages,
# builds with warnings as errors, runs ctest (unit + multi-process integration tests).
# Usage: deploy/run-tests.sh [BUILD_DIR]     (default: build-tests)
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${1:-build-tests}
JOBS=$(nproc)

./deploy/install-deps.sh
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DEVFUSE_WERROR=ON
cmake --build "$BUILD_DIR" -j "$JOBS"
ctest --test-dir "$BUILD_DIR" --output-on-failure -j "$JOBS"
