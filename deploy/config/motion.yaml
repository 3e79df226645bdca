# motion: motion masks of the RGB frames (evfuse/rgb/image -> evfuse/rgb/motion).
# Costs quoted below: ms per 1920x1200 BGR frame on one core of this machine
# (`evfuse bench motion`, vtest.avi upscaled); the frame budget at 50 fps is 20 ms.
service:
  name: motion                  # instance name on evfuse/health
  log_level: info               # trace | debug | info | warn | error | critical | off
  health_rate_hz: 1.0           # Hz (0.01..100), rate of evfuse/health samples
dds:
  domain_id: 0                  # DDS domain (0..232)
  profiles_file: ../dds/evfuse_profiles.xml   # relative to this file
  participant_profile: evfuse_local           # see deploy/dds/evfuse_profiles.xml
input:
  image_topic: evfuse/rgb/image # Image, MONO8 or BGR8 (other encodings are rejected and counted)
  width: 1920                   # px; images of another size are rejected and counted
  height: 1200                  # px
  skip_stale: true              # images waiting: process only the newest (latency stays ~1 frame
                                # when behind; skipped ones count as drops); false = all, in order
processing:
  opencv_threads: 1             # OpenCV worker threads; 0 = OpenCV's default (all cores)
motion:
  difference: two_frame         # two_frame (fusion) | three_frame (calibration: M_t = D_t AND D_t-1)
  mask:
    threshold: 20               # T, grey levels (0..254): moving where |I_t - I_t-1| > T
    blur_kernel: 0              # px, box blur of each grey frame first; 0 = off, else odd 3..31
    open_kernel: 3              # px, elliptical opening of the mask (removes specks); 0 = off
    close_kernel: 0             # px, elliptical closing after the opening (fills gaps); 0 = off
  stabilise: true               # reject camera motion (wind, vibration) before differencing
  camera_motion:                # Shi-Tomasi corners + pyramidal Lucas-Kanade (the paper's check)
    max_features: 400           # Shi-Tomasi: at most this many corners
    quality_level: 0.01         # Shi-Tomasi: relative corner quality (0, 1]
    min_distance_px: 10         # px (full resolution), minimum corner spacing
    block_size: 3               # px, Shi-Tomasi covariation window (at the working scale)
    lk_window: 21               # px, Lucas-Kanade window side (odd, at the working scale)
    lk_levels: 3                # pyramid levels above the base (0..8)
    c_px: 0.5                   # C, px (paper: 0.5): vectors shorter than median + C are camera motion
    rule: residual              # length (paper: |v| < median|v| + C) | residual (|v - median v|)
    model: translation          # translation (median shift) | similarity (RANSAC shift+rotation+scale)
    scale: 0.25                 # corners and flow on the frame resized by this factor (0, 1]
    min_tracks: 8               # fewer camera-motion tracks: no compensation (identity)
    tolerance_px: 0.1           # px, no warp when the camera moved less than this everywhere
  knn:                          # AND with OpenCV's KNN background subtractor (removes ghosts)
    enabled: false
    history: 500                # frames the background model remembers
    dist2_threshold: 400.0      # squared grey distance to the nearest sample for "background"
    detect_shadows: false       # paper: false
    learning_rate: -1.0         # -1 = automatic (1 / min(frames, history)), else [0, 1]
    scale: 0.25                 # the model runs on the frame resized by this factor (0, 1]
  gate_by_tracks: false         # keep only mask regions near an object-motion track (needs stabilise)
  gate_radius_px: 12            # px (0..200), distance from a track to a kept region
output:
  mask_topic: evfuse/rgb/motion # MONO8 Image, 255 = moving; header.stamp_ns = the image's stamp
  difference_topic: ""          # "" = off; else also the raw difference mask (before KNN and gate)
  sensor_id: 0                  # header.sensor_id of the published masks
  report_path: ""               # "" = off; else a JSON run report written at exit
