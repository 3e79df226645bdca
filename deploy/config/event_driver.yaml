# event_driver: event camera driver. Replays a recording and publishes evfuse/events/*.
service:
  name: event_driver            # instance name on evfuse/health
  log_level: info               # trace | debug | info | warn | error | critical | off
  health_rate_hz: 1.0           # Hz, rate of evfuse/health samples
dds:
  domain_id: 0
  profiles_file: ../dds/evfuse_profiles.xml   # relative to this file
  participant_profile: evfuse_local
source:
  kind: file                    # file (live Prophesee cameras need OpenEB; see README)
  path: ../../../shared/data/events/gen3_640x480.evt2.raw   # relative to this file
  format: auto                  # auto | evt2 | evt21 | evt3 | dat | csv
  width: 0                      # px; 0 = from the file header
  height: 0                     # px; 0 = from the file header
  speed: 1.0                    # 1 = real time, 2 = twice as fast, 0 = as fast as possible
  loop: false                   # restart at the end (sensor time keeps increasing)
  start_at_unix_s: 0            # s since the Unix epoch (common clock) at which sensor time 0 is replayed;
                                # 0 = the first event at once. Give every replaying service the same
                                # value to keep their streams aligned (needs speed > 0)
  chunk_bytes: 65536            # bytes decoded per step
  sensor_id: 0                  # written into every header
output:
  packet_duration_s: 0.001      # s of sensor time per packet
  max_events: 65536             # events per packet at most (<= 65536); fuller slices are split
  events_topic: evfuse/events/packets
  triggers_topic: evfuse/events/triggers
  wait_for_subscribers_s: 5.0   # s to wait for an events subscriber before replay starts
  match_settle_s: 0.5           # s after the first match, so the reader also matches the writer
  recreate_writer_after_s: 0.5  # s of failed packet loans (pool lost to aborted writes, Fast DDS
                                # 2.9.1) before the events writer is replaced; 0 = never, max 60
                                # (volatile topics: what is sent before that is not delivered)
time_guard:                     # keeps sensor time ordered; corrupt time words cause jumps
  clamp_back_s: 0.001           # s, backward steps up to this are clamped (sensors step back a bit)
  max_jump_s: 0.5               # s, a jump (either way) larger than this is held as suspect ...
  confirm_s: 0.02               # s, ... and kept once the held run spans this much sensor time
                                # (a corrupt time word lasts to the next one: 64 us EVT2, 4 ms EVT3)
anti_flicker:                   # removes pixels blinking at mains-driven light frequencies
  enabled: false
  mains_hz: [100, 120]          # Hz, flicker frequencies (twice the mains frequency)
  tolerance: 0.1                # relative half-width of each band
  band_min_hz: 0                # Hz, extra band [min, max]; off when band_max_hz is 0
  band_max_hz: 0
  block_size: 1                 # px, cell edge
  confirm_periods: 2            # in-band periods before a cell counts as flickering
  max_confidence: 6             # saturation of the per-cell confidence
  merge_window_s: 0.0015        # s, rises closer than this are merged
