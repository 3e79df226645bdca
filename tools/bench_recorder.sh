#!/usr/bin/env bash
# @brief The recorder under load: a publisher process sends 1920x1200 BGR frames at 50 Hz over
# zero-copy data sharing (`evfuse bench dds-worker`, a fresh pattern and checksum per frame, as a
# camera would: 345 MB/s) and evfuse-event_driver replays the densest real recording (Gen4.1
# EVT 3.0, ~25 Mev/s bursts) looped at real time, while `evfuse record` writes both to MCAP for
# SECONDS; prints the recorder's run report (per-topic received / written / dropped, MB/s) as JSON.
# Usage: tools/bench_recorder.sh BUILD_DIR [SECONDS=60] [COMPRESSION=zstd]
#   (EVFUSE_BENCH_STREAMS=frames,events by default; frames or events alone for a baseline)
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
BUILD=$(cd "${1:?usage: tools/bench_recorder.sh BUILD_DIR [SECONDS] [COMPRESSION]}" && pwd)
SECS=${2:-60}
COMPRESSION=${3:-zstd}
EVENTS=${EVFUSE_BENCH_EVENTS:-$ROOT/../shared/data/events/gen41_evk3_1280x720.evt3.raw}
[ -f "$EVENTS" ] || { echo "bench_recorder: $EVENTS not found (EVFUSE_BENCH_EVENTS)" >&2; exit 2; }
W=$(mktemp -d /tmp/evfuse-bench-recorder.XXXXXX)
trap 'kill $(jobs -p) 2>/dev/null || true; wait || true; rm -rf "$W"' EXIT
EV=$BUILD/tools/evfuse
P="$ROOT/deploy/dds/evfuse_profiles.xml"
sed -e "s|profiles_file: ../dds/|profiles_file: $ROOT/deploy/dds/|" \
  -e "s|  name: event_driver |  name: bench_ev_$$ |" \
  -e "s|path: ../../../shared/data/events/gen3_640x480.evt2.raw|path: $EVENTS|" -e "s|loop: false |loop: true  |" \
  -e "s|events_topic: evfuse/events/packets|events_topic: evfuse/bench/$$/events/packets|" \
  -e "s|triggers_topic: evfuse/events/triggers|triggers_topic: evfuse/bench/$$/events/triggers|" \
  deploy/config/event_driver.yaml > "$W/ev.yaml"
"$EV" record --topics "evfuse/bench/$$/rgb/image:Image,evfuse/bench/$$/events/packets:EventPacket" \
  --out "$W/load.mcap" --duration "$((SECS + 4))" --compression "$COMPRESSION" --profiles "$P" \
  --report "$W/report.json" --progress 10 &
rec=$!
sleep 1
STREAMS=${EVFUSE_BENCH_STREAMS:-frames,events}
[[ $STREAMS == *frames* ]] && "$EV" bench dds-worker --role pub --transport zero_copy --stream frames \
  --topic "evfuse/bench/$$/rgb/image" --profiles "$P" --count "$((SECS * 50))" --rate 50 \
  > "$W/frames.json" 2> "$W/frames.log" &
[[ $STREAMS == *events* ]] && "$BUILD/services/event_driver/evfuse-event_driver" -c "$W/ev.yaml" --run-for "$SECS" --log-level warn \
  2> "$W/ev.log" &
wait "$rec"
echo "bench_recorder: frame publisher: $(tail -n 1 "$W/frames.json")" >&2
"$EV" mcap info "$W/load.mcap" >&2
cat "$W/report.json"
