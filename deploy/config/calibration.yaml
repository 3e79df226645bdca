# The calibration service (evfuse-calibration): collects RGB frames and events from DDS,
# calibrates the event -> RGB transform with the algorithm settings of calibration_algorithm.yaml (its
# `calibration:` map, shared with `evfuse calibrate`), publishes it on evfuse/calibration/extrinsic
# and keeps monitoring the alignment for drift. Every key is required; unknown keys are errors.
service:
  name: calibration             # instance name on evfuse/health
  log_level: info               # trace | debug | info | warn | error | critical | off
  health_rate_hz: 1.0           # Hz, rate of evfuse/health samples
dds:
  domain_id: 0
  profiles_file: ../dds/evfuse_profiles.xml   # relative to this file
  participant_profile: evfuse_local
algorithm:
  config: calibration_algorithm.yaml   # file with the `calibration:` map (relative to this file)
input:
  rgb_topic: evfuse/rgb/image   # BGR8 or MONO8 Image, header.stamp_ns = capture time (common clock)
  events_topic: evfuse/events/packets   # EventPacket; header.stamp_ns <-> t_begin_us maps sensor time
  rgb_time_offset_s: 0.0        # s added to every RGB stamp before it is mapped to event sensor
                                # time (0 with one common clock; replays that start apart need it)
schedule:
  mode: once                    # once (first full window, then monitor) | periodic | on_demand (SIGUSR1)
  window_s: 4.0                 # s of event sensor time per calibration (RGB frames + all events of
                                # that span); 2 s of the simulated day scene was degenerate
  max_fps: 12.5                 # Hz, RGB frames kept per second at most (subsampled); memory =
                                # window_s * max_fps * frame bytes (4 s x 12.5 x 6.9 MB = 345 MB)
  period_s: 600                 # s between calibrations in periodic mode (start to start)
acceptance:
  max_error_px: 4.0             # RGB px, largest reprojection_error_px published (the edge pairs
                                # carry a 2-3 px timing bias even for a perfect transform)
monitor:
  enabled: true                 # score the published transform on the newest data
  period_s: 2.0                 # s between checks
  frames: 4                     # RGB frames averaged per check (the newest ones with moving edges)
  tolerance_px: 2.0             # RGB px, a warped event edge point within this of an RGB moving
                                # edge counts as aligned
  drift_ratio: 0.7              # a score below drift_ratio * baseline is a failed check
  confirm: 3                    # consecutive failed checks before drift is reported
  recalibrate_on_drift: true    # start a new calibration when drift is reported
output:
  topic: evfuse/calibration/extrinsic   # ExtrinsicCalibration, profile calibration_writer
  sensor_id: 0                  # written into every header
  result_path: ""               # "" = off; else a YAML (relative to this file) rewritten
                                # atomically with every published calibration, in the format of
                                # `evfuse calibrate --out` (evfuse.calibration.v1)
