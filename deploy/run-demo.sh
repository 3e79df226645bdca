#!/usr/bin/env bash
# @brief The main job on a fresh Debian 12 machine: installs the packages, builds, and runs the
# pipeline that exists so far as separate processes over Fast DDS, in stages:
# 1. (optional) the event/RGB pipeline on a real recording (../shared/data/events/
#    gen3_640x480.evt2.raw, or EVFUSE_DEMO_RECORDING) and a real video (opencv-doc's vtest.avi, or
#    EVFUSE_DEMO_VIDEO); checked before the build: a fresh clone has no ../shared, so when the
#    default recording is missing (or EVFUSE_DEMO_NO_REAL=1) this stage alone is skipped and every
#    other stage runs on generated data; a set EVFUSE_DEMO_RECORDING that is missing is an error:
#   evfuse-event_driver  replays the recording in a loop at real time -> evfuse/events/packets
#   evfuse-event_frames  spatiotemporal filter (E = 30), 5 ms frames at 50 Hz -> evfuse/events/frame
#   evfuse-rgb_capture   replays the video in a loop at its rate -> evfuse/rgb/image
#   evfuse-motion        camera-shake rejection + two-frame motion masks -> evfuse/rgb/motion
#   evfuse-health_monitor  evfuse/health of every process (all stages) -> status table + health.jsonl
# 2. targetless calibration on a simulated day scene with a known transform (evfuse simulate;
#   a night-dark scene of the same cameras is simulated too, for stage 3):
#   evfuse-rgb_capture + evfuse-event_driver replay it with a shared start at quarter speed,
#   evfuse-calibration calibrates from the traffic -> evfuse/calibration/extrinsic (+ a YAML that
#   evfuse calibrate --eval scores against the ground truth: calibration_eval.json),
#   evfuse-event_frames warps its frames into the RGB image with the published transform;
# 3. fusion over DDS: a second replay of the day scene, then the night-dark scene, event frames
#   aligned by the published
#   transform at every RGB stamp; evfuse-motion (motion_sim) masks the RGB frames; evfuse-blend
#   pairs RGB images and aligned event frames by stamp (Early Fusion, alpha 0.5) ->
#   evfuse/fusion/blended; evfuse-detector@rgb (shipped rgb model), @eb (shipped eb model, on the
#   aligned event frames) and @ef (the rgb model on the blends) -> evfuse/detections/{rgb,eb,ef};
#   evfuse-fusion pairs detections and masks by stamp and runs STLF -> evfuse/fusion/objects;
#   meanwhile evfuse-recorder records every evfuse topic to demo.mcap (+ recorder_report.json)
#   and evfuse listen (the traffic-control-center consumer, over UDP) receives the fused objects
#   -> fused_objects_live.json (OpenLABEL) + listen.jsonl (JSON lines, rate and latency summary);
#   then evfuse mcap info on the recording and evfuse mcap export of its fused objects
#   (export_objects/);
# 4. offline with the services' code, per scene: evfuse detect (rgb, eb), evfuse motion, evfuse
#   fuse (SLF, STLF), evfuse eval (AP50 against the scene's labels -> eval.md, eval_night.md) and
#   evfuse viz (side-by-side videos in the paper's colours: fused_stlf.avi, fused_stlf_night.avi);
# 5. the benchmarks (evfuse bench dds: two processes, zero-copy vs UDP; bench events, on the
#   real recordings of ../shared/data/events or else the simulated scene's events; motion; fusion);
# and ends with "== summary": the key figures, one per line, with the files they come from.
# Usage: deploy/run-demo.sh [BUILD_DIR]      (default: build-demo; outputs in EVFUSE_DEMO_OUT,
#   default demo-out; EVFUSE_DEMO_SECONDS=10: length of stage 1; EVFUSE_DEMO_NO_REAL=1: skip stage
#   1 as if the recording were missing, e.g. to test a fresh clone's path; EVFUSE_DEMO_QUICK=1:
#   stages 2-4 only, as the test command runs it under CI; a BUILD_DIR that is already configured
#   is built as it is, e.g. the tests' build)
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
BUILD_DIR=${1:-build-demo}
OUT=${EVFUSE_DEMO_OUT:-$ROOT/demo-out}
SECONDS_TO_RUN=${EVFUSE_DEMO_SECONDS:-10}
DEFAULT_RECORDING=$ROOT/../shared/data/events/gen3_640x480.evt2.raw
RECORDING=${EVFUSE_DEMO_RECORDING:-$DEFAULT_RECORDING}
VIDEO=${EVFUSE_DEMO_VIDEO:-/usr/share/doc/opencv-doc/examples/data/vtest.avi}
VIDEO_W=${EVFUSE_DEMO_VIDEO_WIDTH:-768}   # the motion service checks the frame size
VIDEO_H=${EVFUSE_DEMO_VIDEO_HEIGHT:-576}

QUICK=${EVFUSE_DEMO_QUICK:-0}
./deploy/install-deps.sh
[ "$QUICK" = 1 ] && EVFUSE_DEMO_NO_REAL=1
# The real recording is optional (a fresh clone has no ../shared): checked before the build.
REAL=1
if [ "${EVFUSE_DEMO_NO_REAL:-0}" = 1 ]; then
  REAL=0
  echo "run-demo: skipping the real-recording stage (EVFUSE_DEMO_NO_REAL=1); the other stages run on generated data"
elif [ -n "${EVFUSE_DEMO_RECORDING:-}" ]; then
  [ -f "$RECORDING" ] || { echo "run-demo: EVFUSE_DEMO_RECORDING not found: $RECORDING" >&2; exit 1; }
elif [ ! -f "$RECORDING" ]; then
  REAL=0
  echo "run-demo: skipping the real-recording stage: $RECORDING not found (no ../shared data; set EVFUSE_DEMO_RECORDING); the other stages run on generated data"
fi
if [ "$REAL" = 1 ] && [ ! -f "$VIDEO" ]; then
  echo "run-demo: video not found: $VIDEO (apt-get install opencv-doc)" >&2; exit 1
fi
if [ -f "$BUILD_DIR/CMakeCache.txt" ]; then  # an existing build (e.g. the tests' in CI): as it is
  cmake -S . -B "$BUILD_DIR" > /dev/null
else
  cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release -DEVFUSE_BUILD_TESTS=OFF > /dev/null
fi
cmake --build "$BUILD_DIR" -j "$(nproc)"
mkdir -p "$OUT"

# Demo configs: the defaults of deploy/config with absolute paths and demo outputs.
config_as() {  # config_as NAME OUT-NAME SED-EXPRESSION...
  local name=$1 out=$2; shift 2
  sed -e "s|profiles_file: ../dds/|profiles_file: $ROOT/deploy/dds/|" "$@" \
    "deploy/config/$name.yaml" > "$OUT/$out.yaml"
}
config() { local name=$1; shift; config_as "$name" "$name" "$@"; }
config health_monitor -e "s|json_lines_path: \"\"|json_lines_path: \"$OUT/health.jsonl\"|"
config event_frames -e "s|report_path: \"\"|report_path: \"$OUT/event_frames_report.json\"|"
config event_driver -e "s|path: ../../../shared/data/events/gen3_640x480.evt2.raw|path: $RECORDING|" \
  -e "s|loop: false |loop: true  |"
config rgb_capture -e "s|^source: aravis|source: files|" -e "s|  path: \"\"|  path: $VIDEO|" \
  -e "s|loop: false|loop: true|" -e "s|report_path: \"\"|report_path: \"$OUT/rgb_capture_report.json\"|"
config motion -e "s|width: 1920 |width: $VIDEO_W |" -e "s|height: 1200|height: $VIDEO_H|" \
  -e "s|report_path: \"\"|report_path: \"$OUT/motion_report.json\"|"

# The replay configs of the simulated scene (rgb_capture_sim, event_driver_sim), quarter speed,
# with a shared start at unix time $1 (both processes stamp the same instant alike).
sim_replay_configs() {
  local sim=$SIM start_at=$1
  config_as rgb_capture rgb_capture_sim -e "s|^source: aravis|source: files|" \
    -e "s|  path: \"\"|  path: $sim/rgb|" -e "s|timestamps_csv: \"\"|timestamps_csv: $sim/rgb_timestamps.csv|" \
    -e "s|speed: 1.0|speed: 0.25|" -e "s|wait_for_subscribers_s: 0 |wait_for_subscribers_s: 30 |" \
    -e "s|start_at_unix_s: 0 |start_at_unix_s: $start_at |" -e "s|name: rgb_capture|name: rgb_capture_sim|"
  config_as event_driver event_driver_sim \
    -e "s|path: ../../../shared/data/events/gen3_640x480.evt2.raw|path: $sim/events.raw|" \
    -e "s|speed: 1.0|speed: 0.25|" -e "s|wait_for_subscribers_s: 5.0|wait_for_subscribers_s: 30|" \
    -e "s|start_at_unix_s: 0 |start_at_unix_s: $start_at |" -e "s|name: event_driver |name: event_driver_sim |"
}

# Replays the simulated scene once (rgb_capture_sim + event_driver_sim) and waits for its end;
# $1 = what to wait for meanwhile (a file that must appear), "" = nothing.
replay_sim() {
  "$BIN/rgb_capture/evfuse-rgb_capture" -c "$OUT/rgb_capture_sim.yaml" 2>> "$OUT/rgb_capture_sim.log" &
  local rgb_pid=$!
  "$BIN/event_driver/evfuse-event_driver" -c "$OUT/event_driver_sim.yaml" 2>> "$OUT/event_driver_sim.log" &
  local driver_pid=$!
  if [ -n "$1" ]; then
    for _ in $(seq 240); do [ -f "$1" ] && break; sleep 0.5; done
  fi
  wait "$rgb_pid" "$driver_pid" || true
}

# Targetless calibration over DDS on a simulated recording (4.5 s, 960x600 RGB at 25 fps).
calibration_stage() {
  local sim=$OUT/sim result=$OUT/calibration_result.yaml
  SIM=$sim
  echo "== calibration: simulating a day and a night-dark scene with a known transform (evfuse simulate)"
  "$BUILD_DIR/tools/evfuse" simulate --out "$sim" --seconds 4.5 --seed 1001 --rgb-size 960x600 --rgb-fps 25 \
    --quiet
  "$BUILD_DIR/tools/evfuse" simulate --out "$OUT/sim_night" --seconds 4.5 --seed 1001 --scene night-dark \
    --rgb-size 960x600 --rgb-fps 25 --quiet
  sim_replay_configs "$(python3 -c 'import time; print(f"{time.time() + 8:.3f}")')"
  config calibration \
    -e "s|config: calibration_algorithm.yaml|config: $ROOT/deploy/config/calibration_algorithm.yaml|" \
    -e "s|result_path: \"\"|result_path: $result|"
  config_as event_frames event_frames_aligned -e "s|name: event_frames|name: event_frames_aligned|" \
    -e "s|  rgb_topic: \"\" |  rgb_topic: evfuse/rgb/image |" -e "s|frame_rate_hz: 50 |frame_rate_hz: 0  |" \
    -e "/^alignment:/,/^output:/{s|  enabled: false|  enabled: true|;s|rgb_width: 1920|rgb_width: 960|;s|rgb_height: 1200|rgb_height: 600|}" \
    -e "s|report_path: \"\"|report_path: \"$OUT/event_frames_aligned_report.json\"|"
  config_as motion motion_sim -e "s|name: motion |name: motion_sim |" -e "s|width: 1920 |width: 960  |" \
    -e "s|height: 1200|height: 600 |" -e "s|report_path: \"\"|report_path: \"$OUT/motion_sim_report.json\"|"
  config blend -e "s|report_path: \"\"|report_path: \"$OUT/blend_report.json\"|"
  config fusion -e "s|class_map: ../models/|class_map: $ROOT/deploy/models/|" \
    -e "s|report_path: \"\"|report_path: \"$OUT/fusion_report.json\"|"
  config recorder -e "s|  path: /var/lib/evfuse/recordings/evfuse.mcap|  path: $OUT/demo.mcap|" \
    -e "s|timestamped: true |timestamped: false|" \
    -e "s|report_path: \"\"|report_path: \"$OUT/recorder_report.json\"|"
  local instance
  for instance in rgb eb ef; do
    config "detector_$instance" -e "s|model: ../models/|model: $ROOT/deploy/models/|" \
      -e "s|report_path: \"\"|report_path: \"$OUT/detector_${instance}_report.json\"|"
  done
  rm -f "$result" "$OUT/rgb_capture_sim.log" "$OUT/event_driver_sim.log" "$OUT/demo.mcap" \
    "$OUT/recorder_report.json" "$OUT/fused_objects_live.json" "$OUT/listen.jsonl"
  rm -rf "$OUT/export_objects"
  "$BIN/event_frames/evfuse-event_frames" -c "$OUT/event_frames_aligned.yaml" 2> "$OUT/event_frames_aligned.log" &
  pids+=($!)
  "$BIN/calibration/evfuse-calibration" -c "$OUT/calibration.yaml" 2> "$OUT/calibration.log" &
  pids+=($!)
  echo "== calibration: replaying it at quarter speed; evfuse-calibration calibrates from the traffic"
  replay_sim "$result"
  # Second pass with the published calibration: event frames aligned by it, at every RGB stamp.
  local instance name
  for instance in rgb eb ef; do
    "$BIN/detector/evfuse-detector" -c "$OUT/detector_$instance.yaml" 2> "$OUT/detector_$instance.log" &
    pids+=($!)
  done
  for name in motion_sim:motion blend:blend fusion:fusion; do
    "$BIN/${name#*:}/evfuse-${name#*:}" -c "$OUT/${name%%:*}.yaml" 2> "$OUT/${name%%:*}.log" &
    pids+=($!)
  done
  # Meanwhile: the recorder (every evfuse topic -> demo.mcap) and the TCC consumer (over UDP).
  "$BIN/recorder/evfuse-recorder" -c "$OUT/recorder.yaml" 2> "$OUT/recorder.log" &
  pids+=($!)
  "$BUILD_DIR/tools/evfuse" listen --topics evfuse/fusion/objects:FusedObjectList \
    --profiles "$ROOT/deploy/dds/evfuse_profiles.xml" --openlabel "$OUT/fused_objects_live.json" \
    --json -q > "$OUT/listen.jsonl" 2> "$OUT/listen.log" &
  pids+=($!)
  sim_replay_configs "$(python3 -c 'import time; print(f"{time.time() + 8:.3f}")')"
  echo "== fusion over DDS: replaying the day scene again; motion, blend, detector@rgb/eb/ef, fusion (STLF);"
  echo "   evfuse-recorder records every topic, evfuse listen receives the fused objects over UDP"
  replay_sim ""
  SIM=$OUT/sim_night
  sim_replay_configs "$(python3 -c 'import time; print(f"{time.time() + 3:.3f}")')"
  echo "== fusion over DDS: replaying the night-dark scene (same cameras, same calibration) into the same services"
  replay_sim ""
  SIM=$sim
  sleep 1
  kill -TERM "${pids[@]}"; wait "${pids[@]}" || true; pids=()
  grep -E "calibration published|not published" "$OUT/calibration.log" | sed 's/^.*\] //' || true
  grep -E "extrinsic calibration updated" "$OUT/event_frames_aligned.log" | sed 's/^.*\] //' || true
  if [ ! -f "$result" ]; then
    echo "run-demo: no calibration was published (see $OUT/calibration.log)" >&2
    return 1
  fi
  "$BUILD_DIR/tools/evfuse" calibrate --out "$result" --eval "$sim/calibration_gt.yaml" --json \
    > "$OUT/calibration_eval.json"
  echo "calibration vs ground truth: $(cat "$OUT/calibration_eval.json")"
  echo "event_frames (aligned) report: $(tr -d ' \n' < "$OUT/event_frames_aligned_report.json")"
  grep -E "\] calibration +(running|degraded)" "$OUT/health_monitor.log" | tail -n 1 || true
  local report
  for report in detector_rgb detector_eb detector_ef blend fusion; do
    echo "$report report: $(python3 -c 'import json, sys; print(json.dumps(json.load(open(sys.argv[1])), separators=(",", ":")))' "$OUT/${report}_report.json")"
  done
  grep -E "\] (detector_(rgb|eb|ef)|blend|fusion) " "$OUT/health_monitor.log" | tail -n 5 || true
  echo "== recording (evfuse-recorder -> $OUT/demo.mcap)"
  python3 -c 'import json, sys
r = json.load(open(sys.argv[1]))
print("files %s, %.1f MB (%.1f MB payload) in %.1f s, %.2f MB/s, dropped %d, write_error %s" % (
    " ".join(r["files"]), r["file_bytes"] / 1e6, r["payload_bytes"] / 1e6, r["seconds"],
    r["file_mb_per_s"], r["dropped"], r["write_error"] or "none"))
for t, c in sorted(r["channels"].items()):
    print("  %-30s received %6d  written %6d  dropped %d" % (t, c["received"], c["written"],
          c["dropped_queue"] + c["dropped_source"] + c["dropped_write"]))' "$OUT/recorder_report.json"
  "$BUILD_DIR/tools/evfuse" mcap info "$OUT/demo.mcap"
  echo "== evfuse listen (fused objects over UDP -> $OUT/fused_objects_live.json, $OUT/listen.jsonl)"
  tail -n 1 "$OUT/listen.jsonl" | python3 -c 'import json, sys
s = json.load(sys.stdin); t = s["topics"]["evfuse/fusion/objects"]
print("fused object lists received %d (%d OpenLABEL frames) in %.1f s, %.1f Hz, latency p50 %.2f ms,"
      " p99 %.2f ms" % (t["received"], s["openlabel_frames"], s["seconds"], t["rate_hz"],
                        t["latency_p50_ms"], t["latency_p99_ms"]))'
  echo "== evfuse mcap export: evfuse/fusion/objects -> $OUT/export_objects"
  "$BUILD_DIR/tools/evfuse" mcap export "$OUT/demo.mcap" --topic evfuse/fusion/objects \
    --out "$OUT/export_objects" --json > "$OUT/export_objects.json"
  python3 -c 'import json, sys; r = json.load(open(sys.argv[1]))
print("exported %d messages (%s, errors %d): %s" % (r["messages"], r["format"], r["errors"],
                                                    " ".join(r["files"])))' "$OUT/export_objects.json"
  offline_scene day "$sim" ""
  offline_scene night-dark "$OUT/sim_night" "_night"
}

# Offline with the services' code on one scene: $1 name, $2 simulation folder, $3 output suffix.
offline_scene() {
  local scene=$1 sim=$2 x=$3 ev=$BUILD_DIR/tools/evfuse method
  echo "== $scene, offline: evfuse detect (rgb, eb), frames, motion, fuse (SLF, STLF), eval, viz"
  "$ev" detect --model "$ROOT/deploy/models/rgb.onnx" --images "$sim/rgb" \
    --timestamps "$sim/rgb_timestamps.csv" --out "$OUT/detections_rgb$x.json" \
    --draw "$OUT/detections_rgb$x" --quiet
  "$ev" frames --events "$sim/events.raw" --rgb-timestamps "$sim/rgb_timestamps.csv" \
    --calibration "$sim/calibration_gt.yaml" --rgb-size 960x600 --out "$OUT/eb_frames$x" --quiet
  "$ev" detect --model "$ROOT/deploy/models/eb.onnx" --config "$ROOT/deploy/config/detector_eb.yaml" \
    --images "$OUT/eb_frames$x" --timestamps "$sim/rgb_timestamps.csv" \
    --out "$OUT/detections_eb$x.json" --quiet
  "$ev" motion --images "$sim/rgb" --out "$OUT/motion_masks$x" --quiet
  for method in slf stlf; do
    "$ev" fuse --method "$method" --rgb "$OUT/detections_rgb$x.json" --eb "$OUT/detections_eb$x.json" \
      --motion "$OUT/motion_masks$x" --out "$OUT/fused_$method$x.json"
  done
  "$ev" viz --rgb-images "$sim/rgb" --events-images "$OUT/eb_frames$x" \
    --objects "$OUT/fused_stlf$x.json" --layout side --out "$OUT/fused_stlf$x.avi" --quiet
  "$ev" eval --gt "$sim/labels_rgb.json" --pred "rgb=$OUT/detections_rgb$x.json" \
    --pred "eb=$OUT/detections_eb$x.json" --pred "slf=$OUT/fused_slf$x.json" \
    --pred "stlf=$OUT/fused_stlf$x.json" --by scenario --plots "$OUT/eval_plots$x" > "$OUT/eval$x.md"
  sed -n '1,40p' "$OUT/eval$x.md"
  echo "STLF drawn side by side (green both, blue RGB only, red events only): $OUT/fused_stlf$x.avi"
}


pids=()
monitor_pid=
cleanup() {
  for p in "${pids[@]}" $monitor_pid; do kill -TERM "$p" 2>/dev/null || true; done
  wait || true
}
trap cleanup EXIT
BIN=$BUILD_DIR/services
rm -f "$OUT/health.jsonl"
"$BIN/health_monitor/evfuse-health_monitor" -c "$OUT/health_monitor.yaml" 2> "$OUT/health_monitor.log" &
monitor_pid=$!
if [ "$REAL" = 1 ]; then
  "$BIN/event_frames/evfuse-event_frames" -c "$OUT/event_frames.yaml" 2> "$OUT/event_frames.log" &
  pids+=($!)
  "$BIN/motion/evfuse-motion" -c "$OUT/motion.yaml" 2> "$OUT/motion.log" &
  pids+=($!)
  "$BIN/rgb_capture/evfuse-rgb_capture" -c "$OUT/rgb_capture.yaml" 2> "$OUT/rgb_capture.log" &
  pids+=($!)
  echo "== event pipeline: replaying $(basename "$RECORDING") in a loop for ${SECONDS_TO_RUN} s"
  echo "== RGB pipeline: replaying $(basename "$VIDEO") (${VIDEO_W}x${VIDEO_H}) in a loop"
  "$BIN/event_driver/evfuse-event_driver" -c "$OUT/event_driver.yaml" --run-for "$SECONDS_TO_RUN" \
    2> "$OUT/event_driver.log"
  sleep 1
  kill -TERM "${pids[@]}"; wait "${pids[@]}" || true; pids=()
  tail -n 1 "$OUT/event_driver.log"
  tail -n 2 "$OUT/event_frames.log" | head -n 1
  echo "event_frames report: $(tr -d ' \n' < "$OUT/event_frames_report.json")"
  echo "rgb_capture report: $(tr -d ' \n' < "$OUT/rgb_capture_report.json")"
  echo "motion report: $(tr -d ' \n' < "$OUT/motion_report.json")"
  echo "== health table (health_monitor)"
  grep -E "event_driver|event_frames|rgb_capture|motion" "$OUT/health_monitor.log" | tail -n 4
fi

calibration_stage
kill -TERM "$monitor_pid"; wait "$monitor_pid" || true

if [ "$QUICK" = 1 ]; then
  echo "== benchmarks skipped (EVFUSE_DEMO_QUICK=1)"
else
echo "== evfuse bench dds (separate publisher and subscriber processes)"
"$BUILD_DIR/tools/evfuse" bench dds --json --frames 250 --packets 2000 > "$OUT/bench_dds.json"
# The real recordings in ../shared/data/events by default; without them the simulated scene's.
bench_recordings=() bench_note=
if [ "$REAL" = 0 ] || [ ! -f "$DEFAULT_RECORDING" ]; then
  bench_recordings=("$OUT/sim/events.raw") bench_note=", on the simulated scene's events"
fi
echo "== evfuse bench events (one core$bench_note)"
"$BUILD_DIR/tools/evfuse" bench events --json "${bench_recordings[@]}" > "$OUT/bench_events.json"
echo "== evfuse bench motion (one core, 1920x1200)"
"$BUILD_DIR/tools/evfuse" bench motion --json > "$OUT/bench_motion.json"
echo "== evfuse bench fusion (one core, 50 objects per camera)"
"$BUILD_DIR/tools/evfuse" bench fusion --json > "$OUT/bench_fusion.json" 2> /dev/null
python3 - "$OUT" <<'PY'
import json, sys
out = sys.argv[1]
d = json.load(open(f"{out}/bench_dds.json"))
for s in ("frames", "events"):
    e = d[s]
    print(f"{s:7s} zero-copy median {e['zero_copy']['latency_median_ms']:.3f} ms, "
          f"UDP {e['udp']['latency_median_ms']:.3f} ms, ratio {e['udp_over_zero_copy_median']:.1f}x, "
          f"corrupted {e['zero_copy']['corrupted'] + e['udp']['corrupted']}")
f = json.load(open(f"{out}/bench_fusion.json"))
print("fusion per frame (median ms): " + ", ".join(
    f"{k} {v['median_ms']:.3f}" for k, v in f["stages"].items()) +
    f"; assignment 500x500 {f['assignment']['500x500']['median_ms']:.1f} ms")
for r in json.load(open(f"{out}/bench_events.json"))["recordings"]:
    print(f"{r['file']:34s} decode {r['decode_mev_s']:6.0f}  filter {r['spatiotemporal_mev_s']:5.1f}"
          f"  chain {r['chain_mev_s']:5.1f} Mev/s")
PY
fi
echo "== outputs in $OUT"

# The key figures, one per line, with the files they come from.
echo "== summary"
py() { python3 -c "import json, sys; $1" "${@:2}"; }  # py CODE FILE...: CODE reads sys.argv[1:]
echo "calibration vs ground truth: $(py 'e = json.load(open(sys.argv[1]))["eval"]
print("mean %.3f px, rms %.3f px, max %.3f px over %d grid points" % (e["mean_px"], e["rms_px"],
      e["max_px"], e["grid_points"]))' "$OUT/calibration_eval.json")  ($OUT/calibration_eval.json)"
echo "fused objects live: $(py 'l = json.loads(open(sys.argv[1]).read().splitlines()[-1])
o = json.load(open(sys.argv[2]))["openlabel"]; f = json.load(open(sys.argv[3]))
print("%d lists received by evfuse listen (fusion published %d), %d objects in %d OpenLABEL frames"
      " (fusion: %d objects)" % (l["topics"]["evfuse/fusion/objects"]["received"], f["published"],
      sum(len(x.get("objects", {})) for x in o["frames"].values()), len(o["frames"]), f["objects"]))' \
  "$OUT/listen.jsonl" "$OUT/fused_objects_live.json" "$OUT/fusion_report.json")  ($OUT/listen.jsonl, $OUT/fused_objects_live.json, $OUT/fusion_report.json)"
echo "recording: $(py 'r = json.load(open(sys.argv[1])); i = json.load(open(sys.argv[2]))
print("%.1f MB, %d messages on %d channels over %.1f s, %.2f MB/s, dropped %d (%s)" % (
      r["file_bytes"] / 1e6, i["messages"], len(i["channels"]), i["duration_s"], r["file_mb_per_s"],
      r["dropped"], ", ".join("%s %d" % (t, c["dropped_queue"] + c["dropped_source"] + c["dropped_write"])
                             for t, c in sorted(r["channels"].items())
                             if c["dropped_queue"] + c["dropped_source"] + c["dropped_write"]) or "none"))' \
  "$OUT/recorder_report.json" <("$BUILD_DIR/tools/evfuse" mcap info "$OUT/demo.mcap" --json))  ($OUT/demo.mcap, $OUT/recorder_report.json)"
echo "listen latency (capture to arrival, UDP): $(tail -n 1 "$OUT/listen.jsonl" | py 's = json.load(sys.stdin)
t = s["topics"]["evfuse/fusion/objects"]
print("p50 %.2f ms, p99 %.2f ms, max %.2f ms at %.1f Hz" % (t["latency_p50_ms"], t["latency_p99_ms"],
      t["latency_max_ms"], t["rate_hz"]))')  ($OUT/listen.jsonl)"
echo "exported fused objects: $(py 'print(json.load(open(sys.argv[1]))["messages"], "messages")' \
  "$OUT/export_objects.json")  ($OUT/export_objects/)"
py 'title = names = None
for line in open(sys.argv[1]):
    c = [x.strip().strip("*") for x in line.strip().strip("|").split("|")]
    if line.startswith("**"): title = line.strip().strip("*")
    elif c[0] == "Class": names = [x[:-3] for x in c if x.endswith(" AP")]
    elif c[0] == "mAP": print("eval mAP (AP50, %s): %s  (%s)" % (title, ", ".join(
        "%s %s" % (n, v) for n, v in zip(names, [x for x in c[1:] if x])), sys.argv[1]))' "$OUT/eval.md"
py 'title = names = None
for line in open(sys.argv[1]):
    c = [x.strip().strip("*") for x in line.strip().strip("|").split("|")]
    if line.startswith("**"): title = line.strip().strip("*")
    elif c[0] == "Class": names = [x[:-3] for x in c if x.endswith(" AP")]
    elif c[0] == "mAP" and "scenario" in (title or ""): print("eval mAP (AP50, %s): %s  (%s)" % (title, ", ".join(
        "%s %s" % (n, v) for n, v in zip(names, [x for x in c[1:] if x])), sys.argv[1]))' "$OUT/eval_night.md"
echo "outputs: fused objects (OpenLABEL) $OUT/fused_objects_live.json (live, both scenes), $OUT/fused_stlf.json, $OUT/fused_stlf_night.json"
echo "outputs: annotated videos $OUT/fused_stlf.avi (day), $OUT/fused_stlf_night.avi (night-dark)"
echo "outputs: eval tables $OUT/eval.md, $OUT/eval_night.md (plots $OUT/eval_plots/, $OUT/eval_plots_night/)"
echo "outputs: MCAP recording $OUT/demo.mcap (objects exported to $OUT/export_objects/)"
