# evfuse label: a pseudo-labelled dataset from one recording, the TUMTraf Event paper's method
# (see README "Dataset: evfuse label"). Command-line options override label.conf and label.split.
label:
  conf: 0.80                    # L-RGB: RGB detections with score >= conf (paper: 0.80), 0..1
  moving_fraction: 0.1          # share (0..1) of motion-mask pixels inside an L-RGB box that makes
                                # the object moving (as fusion.slf.moving_fraction)
  min_visible_fraction: 0.2     # L-EB: share (0..1) of a box mapped into the event view that must
                                # lie on the sensor; less: the object is out of the event view
  min_calibration_overlap: 0.1  # share (0..1) of the event sensor the calibration must map into the
                                # RGB image; less: the calibration is refused (wrong transform)
  split: "day:train=0.8,val=0.2"  # SCENARIO:SPLIT=SHARE,...[;...]: contiguous blocks in frame
                                # order; a scenario not named goes to test (paper: day -> train/val)
quality:                        # frames excluded from the dataset, each listed with its reason
  min_box_events: 5             # event pixels (!= 127) an L-EB box needs; fewer: the box is empty
  max_empty_share: 0.5          # excluded when more than this share (0..1) of L-EB boxes is empty
  count_window: 2               # frames each side whose L-RGB label counts give a median
  max_count_jump: 3             # excluded when the count differs from that median by more than
  max_count_jump_ratio: 0.5     #   max(max_count_jump, max_count_jump_ratio * median)
configs:                        # the other stages' settings, relative to this file
  event_frames: event_frames.yaml   # filters and the 5 ms accumulation of the event frames
  motion: motion.yaml           # the motion mask (section motion:)
  detector: detector_rgb.yaml   # the RGB detector (section detector:; --model and --conf override)
  blend: blend.yaml             # the Early Fusion blend (section blend: alpha)
