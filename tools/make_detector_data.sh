#!/usr/bin/env bash
# @brief Writes the training and held-out data of the shipped demo detectors with evfuse simulate
# (RGB frames + L-RGB labels) and evfuse frames (the event_frames service's aligned 5 ms frames,
# paper filter E = 30, at every RGB stamp). Day scenes train (the paper: "train during the day");
# held-out seeds of all three scenes test.
# Usage: tools/make_detector_data.sh EVFUSE_BINARY OUT_DIR [TRAIN_SEEDS] [TEST_SEEDS]
#   OUT_DIR/train/day_<seed>/, OUT_DIR/test/<scene>_<seed>/ (rgb/, eb/, labels_rgb.json, ...)
set -euo pipefail
EVFUSE=$1
OUT=$2
TRAIN_SEEDS=${3:-40}
TEST_SEEDS=${4:-4}
JOBS=${JOBS:-2}

one() {  # one DIR SCENE SEED: written into DIR.tmp, renamed to DIR when complete
  set -euo pipefail
  local dir=$1 scene=$2 seed=$3 tmp=$1.tmp
  [ -d "$dir" ] && return 0
  rm -rf "$tmp"
  "$EVFUSE" simulate --out "$tmp" --scene "$scene" --seed "$seed" --seconds 6 \
    --rgb-size 960x600 --rgb-fps 4 --objects 18 --quiet > /dev/null
  "$EVFUSE" frames --events "$tmp/events.raw" --rgb-timestamps "$tmp/rgb_timestamps.csv" \
    --calibration "$tmp/calibration_gt.yaml" --rgb-size 960x600 --out "$tmp/eb" --quiet > /dev/null
  rm -f "$tmp/events.raw"
  mv "$tmp" "$dir"
}
export -f one
export EVFUSE
{
  for s in $(seq 1 "$TRAIN_SEEDS"); do echo "$OUT/train/day_$s day $s"; done
  for scene in day night-lit night-dark; do
    for s in $(seq 1001 $((1000 + TEST_SEEDS))); do echo "$OUT/test/${scene}_$s $scene $s"; done
  done
} | xargs -P "$JOBS" -L 1 bash -c 'one "$0" "$1" "$2"'
echo "make_detector_data: $(ls "$OUT/train" | grep -vc tmp) training and $(ls "$OUT/test" | wc -l) test scenes in $OUT"
