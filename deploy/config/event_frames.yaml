# event_frames: filters event packets, accumulates frames, aligns them into the RGB image.
service:
  name: event_frames
  log_level: info
  health_rate_hz: 1.0           # Hz
dds:
  domain_id: 0
  profiles_file: ../dds/evfuse_profiles.xml
  participant_profile: evfuse_local
input:
  events_topic: evfuse/events/packets
  rgb_topic: ""                 # "" = fixed-rate frames; e.g. evfuse/rgb/image = frames at RGB stamps
  calibration_topic: evfuse/calibration/extrinsic   # "" = static alignment.transform only
sensor:
  width: 640                    # px, event sensor (packets of another size are rejected)
  height: 480
filters:                        # applied in this order; every key is checked even when disabled
  anti_flicker:
    enabled: false
    mains_hz: [100, 120]        # Hz
    tolerance: 0.1
    band_min_hz: 0              # Hz
    band_max_hz: 0              # Hz (0 = no extra band)
    block_size: 1               # px
    confirm_periods: 2
    max_confidence: 6
    merge_window_s: 0.0015      # s
  refractory:
    enabled: false
    period_s: 0.001             # s after a kept event of a pixel
  background_activity:
    enabled: false
    max_dt_s: 0.002             # s, support window of the 8 neighbours
  spatiotemporal:               # the paper's filter: keep if >= min_events in the neighbourhood
    enabled: true
    radius_x: 2                 # px
    radius_y: 2                 # px
    window_s: 0.01              # s
    min_events: 30              # E (paper: 30), the event itself included
  roi:
    enabled: false
    mode: keep_inside           # keep_inside | drop_inside
    rects: [0, 0, 640, 480]     # px, x y width height per rectangle
accumulation:
  kind: polarity                # polarity (paper: 255 ON, 0 OFF, 127 none) | binary | time_surface
  window_s: 0.005               # s (paper: 5 ms)
  frame_rate_hz: 50             # Hz; 0 = only at RGB frame stamps (input.rgb_topic)
  skip_empty: false
  tau_s: 0.005                  # s, time-surface decay
  signed_polarity: false        # time surface: OFF events negative
alignment:                      # warp into the RGB geometry with the extrinsic transform
  enabled: false
  rgb_width: 1920               # px
  rgb_height: 1200              # px
  camera_matrix: [1, 0, 0, 0, 1, 0, 0, 0, 1]   # event camera K (identity = no undistortion)
  distortion: []                # OpenCV coefficients; [] = none
  transform: [3, 0, 0, 0, 2.5, 0, 0, 0, 1]     # event px (x, y, 1) -> RGB px, row-major
output:
  frame_topic: evfuse/events/frame
  sensor_id: 0
  report_path: ""               # "" = off; else a JSON run report written at exit
