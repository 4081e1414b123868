%YAML:1.0
# mbfuse_run / mbfuse_bench configuration (--config FILE). Every key is optional; the values here
# are the defaults. Command-line options given explicitly win over the file. These are the common
# keys; `mbfuse_run --list-options` lists every one (docs/executables.md, "Every option"), and
# `mbfuse_run --print-config` writes a run's whole configuration.
mode: "smoothing"             # model | odometry | reset | reset_gated | ekf | smoothing | batch
init: "points"                # points (model/door.init + door.2d.txt) | groundtruth | auto (found from the frames)
tracker_every_n_frames: 1     # run the model tracker on every n-th frame
motion_prior:                 # where odometry fails: constant velocity
  sigma_m_per_s: 0.3          # position sigma growing this much per second
  sigma_rad_per_s: 1.0
  baseline_s: 0.5             # the velocity is the estimate's over this long before the gap
threads:                      # the results are the same bit for bit with any of these
  concurrent: 1               # the next frame's odometry on a second thread while this one's tracker and fuser run
  read_ahead_frames: 2        # frames read and decoded ahead on a reader thread (0: none)
depth_alignment:              # depth aligned to the model's planes, fused along the directions they observe
  enabled: 1
  with_tracker: 0             # also on frames the tracker's pose was accepted
  information_scale: 0.002    # the pixels' errors are correlated: their information x this
  max_sigma: 0.5              # a direction known worse than this (m; rad at 1 m) is not observed
  sigma_position_floor_m: 0.003
  sigma_rotation_floor_rad: 0.002
relocalization:               # the search for the pose after a loss (always on with init auto)
  enabled: 0
  after_lost_s: 1.0           # search once the tracker has held no frame for this long...
  max_position_sigma_m: 0.5   # ...or the fused position is this uncertain
  region_sigmas: 3.0          # look this many sigmas around the estimate first, doubling if nothing fits
  kidnap_quantile: 0.999      # a found pose beyond this chi-squared quantile (6 dof) restarts the window
fuser:
  gate_quantile: 0.999        # chi-squared gate of absolute poses
  fused_timeout_s: 1.0        # estimates older than this since an accepted absolute are "dead reckoning"
  absolute_correlation_time_s: 0.19  # the tracker's errors of frames dt apart correlate at exp(-dt / this)
  partial_correlation_time_s: 0.0    # the depth fixes' errors dt apart correlate at exp(-dt / this); 0: independent
smoother:
  window_size: 90             # states in the fixed-lag window (3 s at 30 Hz)
  window_duration_s: 0.0      # 0: no bound by time
  huber_threshold: 0.0        # 0: no robust loss on absolute poses
odometry:
  features: "orb"             # orb | sift
  max_features: 1000
  ratio: 0.8                  # Lowe's ratio test
  min_inliers: 20
  covariance_inflation: 1.0
  keyframes: 10               # kept for small loop closures (the paper kept 10)
  loop_every_n_frames: 5
  max_loop_candidates: 2
tracker:
  use_depth: 0                # ViSP dense depth features (see benchmarks/README.md before enabling)
  use_klt: 0
  scanline_visibility: 0      # ViSP's occlusion test: 2-7 ms per frame
  near_clip_m: 0.1            # clipping: no model part behind the camera is ever projected
  far_clip_m: 25.0
  me_range_px: 8              # moving-edge search range
  me_threshold: 5000          # ViSP 3.5's raw contrast threshold
  max_projection_error_deg: 35.0
  projection_error_margin_deg: 5.0
  max_jump_m: 0.08            # largest move from the fuser's prediction
  max_jump_deg: 3.0
  # Covariance from the matched moving-edge sites (docs/model_tracker.md):
  #   inflation x sigma_px^2 x (information of their distances to the unoccluded model)^-1 + floors
  information_inflation: 1.0
  site_match_px: 4.0          # a site farther than this from every visible edge is not used
  min_site_sigma_px: 0.5      # lower bound on the sites' robust spread
  site_correlation: 0.0       # least correlation of sites on one edge (the measured one if larger)
  sigma_position_floor_m: 0.0005   # model accuracy; ViSP's Castle-simu needs ~0.002
  sigma_rotation_floor_rad: 0.00025  # ~0.005 for Castle-simu
  depth_check:                # reject a pose whose model depth disagrees with the measured depth
    enabled: 1
    min_agreement: 0.6        # fraction of ~1,200 rays that must agree
