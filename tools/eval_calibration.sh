#!/usr/bin/env bash
# Accuracy sweep of `evfuse calibrate` on simulated scenes (day, several objects moving at once,
# shadows, RGB camera shake) and on vtest.avi converted with `evfuse simulate --from-video`.
# For each seed: simulate, then calibrate with each variant and --eval against
# calibration_gt.yaml. Prints a Markdown table (median / p90 / max of the mean grid error in RGB
# px, success = error <= 3 px, seconds per run) and writes every run's JSON to WORK/runs.jsonl.
#
# usage: tools/eval_calibration.sh [--evfuse BIN] [--seeds N] [--seconds S] [--shake PX]
#                                  [--work DIR] [--variants "default single"]
#                                  [--ablation "S1 S2 affine"] [--ablation-seeds K] [--no-video]
# `variants` run on every seed, `ablation` variants on the first K seeds (default: all).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
evfuse="$root/build/tools/evfuse"
seeds=10
seconds=1.5
shake=1.5
work=/tmp/evfuse-eval-calibration
variants="default single"
ablation="S1 S2 affine"
ablation_seeds=""
video=1
while [[ $# -gt 0 ]]; do
  case "$1" in
    --evfuse) evfuse=$2; shift 2 ;;
    --seeds) seeds=$2; shift 2 ;;
    --seconds) seconds=$2; shift 2 ;;
    --shake) shake=$2; shift 2 ;;
    --work) work=$2; shift 2 ;;
    --variants) variants=$2; shift 2 ;;
    --ablation) ablation=$2; shift 2 ;;
    --ablation-seeds) ablation_seeds=$2; shift 2 ;;
    --no-video) video=0; shift ;;
    *) echo "eval_calibration: unknown option '$1'" >&2; exit 2 ;;
  esac
done
[[ -x "$evfuse" ]] || { echo "eval_calibration: no evfuse binary at $evfuse (--evfuse)" >&2; exit 2; }
mkdir -p "$work"
runs="$work/runs.jsonl"
: > "$runs"

flags_of() {
  case "$1" in
    default) echo "" ;;
    single) echo "--mode single-object" ;;
    S1) echo "--clusters S1" ;;
    S2) echo "--clusters S2" ;;
    affine) echo "--model affine" ;;
    *) echo "eval_calibration: unknown variant '$1'" >&2; exit 2 ;;
  esac
}

calibrate() {  # scene_dir label variant
  local dir=$1 label=$2 variant=$3 out rc start end
  out="$work/$label-$variant.yaml"
  start=$(date +%s.%N)
  set +e
  json=$("$evfuse" calibrate --rgb "$dir/rgb" --rgb-timestamps "$dir/rgb_timestamps.csv" \
         --events "$dir/events.raw" --out "$out" --eval "$dir/calibration_gt.yaml" --json --quiet \
         $(flags_of "$variant"))
  rc=$?
  set -e
  end=$(date +%s.%N)
  [[ -n "$json" ]] || json='{}'
  python3 -c 'import json,sys; j=json.loads(sys.argv[1]); j.update(scene=sys.argv[2], variant=sys.argv[3], rc=int(sys.argv[4]), wall_s=float(sys.argv[5])); print(json.dumps(j))' \
    "$json" "$label" "$variant" "$rc" "$(echo "$end - $start" | bc)" >> "$runs"
  echo "eval_calibration: $label $variant rc=$rc $(tail -1 "$runs" | python3 -c 'import json,sys; j=json.load(sys.stdin); print(j.get("status"), j.get("eval",{}).get("mean_px"), j.get("eval_edge_chain",{}).get("mean_px"))')" >&2
}

for seed in $(seq 1 "$seeds"); do
  dir="$work/seed$seed"
  if [[ ! -f "$dir/calibration_gt.yaml" ]]; then
    "$evfuse" simulate --out "$dir" --seconds "$seconds" --seed "$seed" --shake "$shake" --quiet \
      > /dev/null
  fi
  for v in $variants; do calibrate "$dir" "seed$seed" "$v"; done
  if [[ -z "$ablation_seeds" || $seed -le $ablation_seeds ]]; then
    for v in $ablation; do calibrate "$dir" "seed$seed" "$v"; done
  fi
done
if [[ $video -eq 1 && -f /usr/share/doc/opencv-doc/examples/data/vtest.avi ]]; then
  dir="$work/vtest"
  if [[ ! -f "$dir/calibration_gt.yaml" ]]; then
    "$evfuse" simulate --from-video /usr/share/doc/opencv-doc/examples/data/vtest.avi \
      --out "$dir" --seconds 4 --seed 1 --quiet > /dev/null
  fi
  for v in default affine; do calibrate "$dir" vtest "$v"; done
fi

python3 - "$runs" <<'PY'
import json, statistics, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
def err(r, key):
    return r[key]["mean_px"] if r.get("status") == "ok" and key in r else float("inf")
def fmt(v):
    return "fail" if v == float("inf") else f"{v:.2f}"
def line(name, errs, secs):
    n = len(errs); ok = sum(e <= 3 for e in errs); s = sorted(errs)
    p90 = s[min(n - 1, int(round(0.9 * (n - 1))))]
    print(f"| {name} | {n} | {fmt(statistics.median(s))} | {fmt(p90)} | {fmt(s[-1])} | "
          f"{ok}/{n} ({100 * ok / n:.0f} %) | {statistics.median(secs):.1f} |")
print("| variant (simulated day scenes) | runs | median px | p90 px | max px | success (<= 3 px) | s/run (median) |")
print("|---|---|---|---|---|---|---|")
variants = []
for r in rows:
    if r["variant"] not in variants: variants.append(r["variant"])
for v in variants:
    sim = [r for r in rows if r["variant"] == v and r["scene"] != "vtest"]
    if not sim: continue
    secs = [r["wall_s"] for r in sim]
    line(f"{v}, final (photometric)", [err(r, "eval") for r in sim], secs)
    line(f"{v}, edge chain only", [err(r, "eval_edge_chain") for r in sim], secs)
print()
print("| scene | variant | status | final px (mean / max) | edge chain px | photometric | s |")
print("|---|---|---|---|---|---|---|")
for r in rows:
    e = r.get("eval", {}); c = r.get("eval_edge_chain", {})
    print(f"| {r['scene']} | {r['variant']} | {r.get('status')} | "
          f"{fmt(e.get('mean_px', float('inf')))} / {fmt(e.get('max_px', float('inf')))} | "
          f"{fmt(c.get('mean_px', float('inf')))} | "
          f"{'accepted' if r.get('refined') else (r.get('photometric', {}).get('reason') or 'off')} | "
          f"{r['wall_s']:.1f} |")
PY
