#!/usr/bin/env bash
# @brief The main job on a fresh Debian 12 machine: installs the packages, builds, and runs the
# pipeline that exists so far as separate processes over Fast DDS:
#   - evfuse-health_monitor (service, YAML config, systemd-style lifecycle) watching evfuse/health
#   - `evfuse bench dds`: publisher and subscriber processes streaming 1920x1200x3 frames at 50 Hz
#     and 1 MiB event packets, zero-copy vs UDP, every sample verified
# Usage: deploy/run-demo.sh [BUILD_DIR]      (default: build)
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${1:-build}
OUT_DIR=${EVFUSE_DEMO_OUT:-$PWD/demo-out}

./deploy/install-deps.sh
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build "$BUILD_DIR" -j "$(nproc)"
mkdir -p "$OUT_DIR"

BIN=$BUILD_DIR
pids=()
cleanup() { for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done; wait || true; }
trap cleanup EXIT

sed "s|json_lines_path: \"\"|json_lines_path: \"$OUT_DIR/health.jsonl\"|" \
  deploy/config/health_monitor.yaml > "$OUT_DIR/health_monitor.yaml"
sed -i "s|profiles_file: ../dds/|profiles_file: $PWD/deploy/dds/|" "$OUT_DIR/health_monitor.yaml"
"$BIN/services/health_monitor/evfuse-health_monitor" --config "$OUT_DIR/health_monitor.yaml" \
  2> "$OUT_DIR/health_monitor.log" &
pids+=($!)

echo "== evfuse bench dds (separate publisher and subscriber processes)"
"$BIN/tools/evfuse" bench dds --json --frames 250 --packets 2000 | tee "$OUT_DIR/bench_dds.json"

kill -TERM "${pids[@]}"; wait "${pids[@]}" || true; pids=()
echo "== health monitor status table (last lines)"
tail -n 5 "$OUT_DIR/health_monitor.log"
echo "== outputs in $OUT_DIR"
