# rgb_capture: GigE Vision camera (Aravis) or recorded frames -> evfuse/rgb/image (BGR8).
service:
  name: rgb_capture
  log_level: info
  health_rate_hz: 1.0           # Hz
dds:
  domain_id: 0
  profiles_file: ../dds/evfuse_profiles.xml
  participant_profile: evfuse_local
source: aravis                  # aravis (live camera) | files (video file or image folder)
camera:                         # used when source: aravis (Basler acA1920-50gc defaults)
  address: 192.168.10.20        # camera IPv4 address; "" = find camera.serial by GigE discovery
  serial: ""                    # expected serial number; "" = accept any camera at the address
  pixel_format: BayerRG8        # Mono8 | BayerRG8 | BayerGR8 | BayerGB8 | BayerBG8 | RGB8 | BGR8
  roi: [0, 0, 1920, 1200]       # px: x y width height; width/height 0 = rest of the sensor
  exposure_us: 5000             # us (ExposureTimeAbs on Basler, ExposureTime in SFNC)
  gain: 0                       # camera units (GainRaw on Basler, dB for SFNC Gain)
  frame_rate_hz: 50             # Hz (AcquisitionFrameRateAbs / AcquisitionFrameRate); software trigger rate
  packet_size: 0                # bytes per GVSP packet; 0 = negotiate the largest the path allows
  packet_delay_ticks: 0         # GevSCPD inter-packet delay, camera timestamp ticks
  trigger: off                  # off (free run) | software (the service triggers at frame_rate_hz) | hardware
  trigger_source: Line1         # input used when trigger: hardware
  buffers: 8                    # stream buffers queued to Aravis
  frame_timeout_s: 0.1          # s, one wait for a frame
  lost_after_s: 1.0             # s without a complete frame = camera lost: reconnect
  clock_window: 200             # frames in the camera-clock -> common-clock offset window (min filter)
files:                          # used when source: files
  path: ""                      # video file (any OpenCV/FFmpeg format) or folder of images (sorted by name)
  timestamps_csv: ""            # CSV "frame,t_us" (frame = image file name, or index for a video); "" = fps
  fps: 0                        # Hz; 0 = the video's own rate (an image folder needs fps or the CSV)
  speed: 1.0                    # 1 = recorded rate, 2 = twice as fast, 0 = as fast as possible
  loop: false                   # start again at the end (otherwise the service exits 0)
  wait_for_subscribers_s: 0     # s, wait this long for a first subscriber before replaying
  start_at_unix_s: 0            # s since the Unix epoch (common clock) at which recording time 0 is
                                # replayed; 0 = the first frame at once. Give every replaying service
                                # the same value to keep their streams aligned (needs speed > 0)
reconnect:
  on_missing_at_start: wait     # wait (retry until the camera appears) | error (exit 3)
  initial_delay_s: 0.5          # s, first retry delay after a failure or loss
  max_delay_s: 8.0              # s, back-off cap (the delay doubles after each failed attempt)
output:
  topic: evfuse/rgb/image
  sensor_id: 1
  undistort: ""                 # intrinsics YAML written by `evfuse intrinsics`; "" = no undistortion
  checksum: true                # fill Image.checksum (about 1 ms per 6.9 MB frame)
  report_path: ""               # "" = off; else a JSON run report written at exit
