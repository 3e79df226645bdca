# Targetless event -> RGB calibration (evfuse calibrate; the future calibration service reads the
# same section). Every key is required; unknown keys are errors. Pixels: "event px" = event
# camera pixels, "RGB px" = RGB camera pixels (full resolution).
calibration:
  model: homography             # affine | homography (the scene is near-planar)
  frames:
    first: 2                    # first RGB frame index used by the edge chain (0-based)
    step: 2                     # use every step-th frame
    max_pairs: 40               # frame pairs used by the edge chain; 0 = all
  prior:                        # rough event -> RGB mapping used to pair cluster centroids
    kind: fit                   # fit (event image scaled to fit the RGB image, centred) | transform
    transform: [1, 0, 0, 0, 1, 0, 0, 0, 1]  # used when kind = transform; 9 numbers row-major
  event_edges:                  # step 1: binary image of the events before each RGB frame
    window_us: 5000             # us, events in [t_i - window, t_i] (paper: 5 ms), polarity ignored
    enhance: true               # hit-miss with K_verti, K_horiz, K_diag1, K_diag2 (3-px lines) after
                                # the 3x3 dilation and 3x3 median
    min_votes: 2                # E = sum of the four hit-miss images (0..4); edge where E >= this
    max_points: 1500            # points per frame kept (evenly strided)
    min_component_px: 15        # px, 8-connected edge components smaller than this are noise
  rgb_edges:                    # step 2: RGB moving edges = Canny of the middle frame AND the
                                # dilated three-frame motion mask (which lies on its edges)
    motion:                     # evfuse_vision MotionPipeline (keys as in deploy/config/motion.yaml)
      difference: three_frame   # paper: three-frame difference
      mask:
        threshold: 10           # T, grey levels (paper: 10)
        blur_kernel: 0          # px box blur before differencing; 0 = off, else odd 3..31
        open_kernel: 0          # px opening of the mask; 0 = off
        close_kernel: 0         # px closing of the mask; 0 = off
      stabilise: true           # camera-motion rejection before differencing
      camera_motion:
        max_features: 400       # Shi-Tomasi corners
        quality_level: 0.01     # Shi-Tomasi relative quality
        min_distance_px: 10     # px, corner spacing
        block_size: 3           # px, Shi-Tomasi window
        lk_window: 21           # px, LK window (odd)
        lk_levels: 3            # LK pyramid levels
        c_px: 0.5               # C, px (paper: 0.5): shorter than median + C = camera motion
        rule: length            # length (paper) | residual
        model: translation      # translation | similarity
        scale: 0.25             # flow on the frame resized by this factor (0, 1]
        min_tracks: 8           # fewer camera tracks: identity
        tolerance_px: 0.1       # px, no warp below this motion
      knn:                      # KNN background subtraction (paper: on)
        enabled: true
        history: 500            # frames
        dist2_threshold: 400.0  # squared grey distance
        detect_shadows: false   # paper: false
        learning_rate: -1.0     # -1 = automatic
        scale: 0.25             # model on the frame resized by this factor (0, 1]
      gate_by_tracks: false     # keep only mask regions near object tracks
      gate_radius_px: 12        # px
    canny_low: 50               # Canny lower hysteresis threshold, grey levels
    canny_high: 150             # Canny upper threshold, grey levels
    blur_kernel: 3              # px Gaussian blur before Canny; 0 = off, else odd
    mask_dilate: 5              # px, dilation of the motion mask before the AND (odd; 1 = off)
    max_points: 1500            # points per frame kept (evenly strided)
  stabilise:                    # RGB shake of each frame against the first (LK on the background);
    enabled: true               # RGB points and log images are moved to the mean pose
    camera_motion:
      max_features: 400
      quality_level: 0.01
      min_distance_px: 10       # px
      block_size: 3             # px
      lk_window: 21             # px
      lk_levels: 3
      c_px: 0.5                 # px
      rule: residual            # residual: an object moving against the shake is not the camera
      model: translation        # the shake is an image translation
      scale: 0.5
      min_tracks: 8
      tolerance_px: 0.01        # px
  clusters:                     # step 3: DBSCAN per modality, pairs by Jonker-Volgenant
    mode: clusters              # clusters (paper) | single_object (previous method: no clustering)
    event:
      eps_px: 12                # event px (paper S1: 150, S2: 70; --clusters S1|S2)
      min_samples: 2            # s_min (S1 and S2: 2)
    rgb:
      eps_px: 30                # RGB px (paper S1: 150, S2: 40)
      min_samples: 2            # s_min
    min_cluster_points: 10      # smaller clusters are ignored
    max_centroid_distance_px: 300  # RGB px; farther cluster pairs are dropped
  pairs:                        # step 4: point pairs inside each cluster pair
    percentile_lo: 13           # %, rectangle lower percentile (paper: 13)
    percentile_hi: 87           # %, rectangle upper percentile (paper: 87)
    outlier_percentile: 70      # %, l_70
    outlier_ratio: 0.5          # drop i where (l_i - l_70) / l_i > this
    min_assignments: 10         # M: cluster pairs with fewer assignments are dropped
    max_points: 250             # points per cluster given to the assignment (evenly strided)
  ransac:                       # step 5a
    threshold_px: 8.0           # RGB px, inlier transfer error
    iterations: 2000            # most hypotheses
    confidence: 0.999           # early stop
    min_inliers: 12             # fewer: too_few_pairs
    seed: 1                     # sample order
  icp:                          # step 5b: point-to-point ICP over all frame pairs
    iterations: 30
    max_distance_px: 30         # RGB px, first gate
    min_distance_px: 6          # RGB px, final gate
    anneal: 0.8                 # gate factor per iteration
    tolerance_px: 0.01          # RGB px, convergence
    min_pairs: 20               # fewer pairs in the gate: stop
  photometric:                  # final stage: signed events vs RGB log-intensity change
    enabled: true
    sigmas_px: [6.0, 3.0, 1.5, 0.8]  # event px, Gaussian blur per level, coarse to fine
    iterations: 12              # Gauss-Newton iterations per level
    rgb_scale: 0.5              # RGB log images resized by this (0, 1]
    gamma: 2.2                  # RGB values linearised as (v / 255)^gamma (1 = already linear)
    log_eps: 0.005              # L = log(linear + log_eps)
    max_intervals: 20           # frame intervals used, spread over the recording
    min_intervals: 3            # fewer: stage skipped
    hot_pixel_fraction: 0.5     # event pixels active in more of the intervals are ignored
    max_change_px: 25           # RGB px; a larger mean change from the edge chain is rejected
    min_correlation: 0.3        # lower final correlation (0..1) is rejected
    tolerance_px: 0.002         # RGB px, convergence of a level
  checks:
    min_edge_points: 30         # frames with fewer edge points in a modality are skipped
    min_point_pairs: 30         # fewer pooled point pairs: too_few_pairs
    min_spread: 0.2             # inliers must span this fraction of the event image (x and y)
    max_scale_ratio: 4          # transform scale within [prior / r, prior * r], else degenerate
    max_scale_variation: 1.5    # local scale max / min over the event-image corners, else degenerate
    max_outside_fraction: 0.5   # mapped event corners within the RGB image grown by this fraction
    min_consistency: 0.8        # photometric stage ran: correlation (0..1) of events vs RGB change
                                # under the final transform below this = degenerate; 0 = off
