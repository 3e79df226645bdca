#!/usr/bin/env bash
# @brief Sets up a fresh Debian 12 machine and runs every evfuse test: installs the packages,
# builds with warnings as errors, fuzzes every decoder (clang, ASan + UBSan; 60 s each under CI,
# EVFUSE_FUZZ_SECONDS to change, 0 to skip), then runs ctest (unit, lint and multi-process
# integration tests over real Fast DDS; the recordings are also checked by the npm MCAP readers
# that `npm ci` installs into tests/mcap_check); under CI also the main job, short
# (EVFUSE_DEMO_QUICK=1 deploy/run-demo.sh with this build).
# Usage: deploy/run-tests.sh [BUILD_DIR]     (default: build-tests)
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${1:-build-tests}
JOBS=$(nproc)
if [ "${CI:-}" = "true" ]; then default_fuzz=60; else default_fuzz=10; fi
FUZZ_SECONDS=${EVFUSE_FUZZ_SECONDS:-$default_fuzz}

./deploy/install-deps.sh
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DEVFUSE_WERROR=ON
cmake --build "$BUILD_DIR" -j "$JOBS"
if [ "$FUZZ_SECONDS" -gt 0 ]; then
  JOBS=$JOBS tests/fuzz/run.sh "$FUZZ_SECONDS"
fi
# The independent MCAP readers (npm @mcap/core, @foxglove/omgidl-*) that check evfuse's recordings,
# at the versions of the committed lock file.
npm ci --prefix tests/mcap_check --no-audit --no-fund --loglevel=error
ctest --test-dir "$BUILD_DIR" --output-on-failure -j "$JOBS"
# Under CI (or with EVFUSE_TEST_DEMO=1) the main job too, short: every service as its own process
# on the simulated day and night-dark scenes, with this build (no second build), no benchmarks.
if [ "${CI:-}" = "true" ] || [ "${EVFUSE_TEST_DEMO:-0}" = 1 ]; then
  EVFUSE_DEMO_QUICK=1 EVFUSE_DEMO_OUT="$PWD/$BUILD_DIR/demo-out" ./deploy/run-demo.sh "$BUILD_DIR"
fi
