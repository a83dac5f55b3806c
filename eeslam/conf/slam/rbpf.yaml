# GMapping-style Rao-Blackwellized particle filter (Grisetti et al., T-RO 2007); see
# eeslam/slam/rbpf.py and docs/ASSUMPTIONS.md. One section per component, each the frozen record
# of eeslam/slam/rbpf_options.py (the single source of defaults: tests/unit/test_slam_options.py
# asserts this file equals them). Values only; instantiated by eeslam.factory.
_target_: eeslam.slam.rbpf.RbpfSlam
range:
  max_range_m: 30.0
  missing_ray_length_m: 5.0
  voxel_filter_m: 0.1           # points used for matching and weighting
map:
  hit_probability: 0.7
  miss_probability: 0.4
  min_probability: 0.12
  max_probability: 0.97
  tile_cells: 32                # copy-on-write map tile side (cells)
  occupied_threshold: 0.65
  free_threshold: 0.35
motion_model:
  odom_alphas: [0.1, 0.2, 0.1, 0.2]   # GMapping srr, srt, str, stt
likelihood:
  kernel_cells: 1               # likelihood search kernel half-width
  sigma_score_m: 0.05
  sigma_likelihood_m: 0.075
  obs_sigma_gain: 3.0           # log-weight increments divided by this (GMapping's obsSigmaGain)
scan_matcher:
  step_m: 0.05
  step_deg: 3.0
  step_per_m: 0.0               # >0: initial steps grow to this x odometry travel (then halved to the above)
  step_deg_per_m: 0.0
  refinements: 3                # GMapping 5; the proposal samples +-1 cell / 0.5 deg around it (ASSUMPTIONS)
  min_score_fraction: 0.1       # scan match accepted when score > this x points (0.3 rejects
                                # partial-overlap matches of sparse scans; ASSUMPTIONS #19)
search_window:                  # lattice search on the best particle's map seeding the matcher
  linear_window_m: 0.15         # window = base + per-metre/per-radian part of the motion since
  linear_window_per_m: 0.2      # the last processed scan (graph's real_time_csm values); all 0: off
  angular_window_deg: 10.0
  angular_window_per_rad: 0.2
  angular_window_deg_per_m: 5.0
  max_linear_window_m: 0.6
  max_angular_window_deg: 30.0
  linear_step_m: 0.1
  angular_step_deg: 2.0
particles:
  n_particles: 30
  resample_threshold: 0.5       # resample when N_eff < this x N
# GMapping processes a scan only after linearUpdate m or angularUpdate rad of odometry, or
# temporalUpdate s (< 0: off); between them particles follow the odometry and maps do not change.
# turtlebot3_slam gmapping_params.yaml: 1.0 m, 0.2 rad (11.46 deg), 0.5 s, 100 particles; we keep
# GMapping's 30 particles and no temporal update (cost; docs/ASSUMPTIONS.md).
update:
  linear_update_m: 1.0
  angular_update_deg: 11.46
  temporal_update_s: -1.0       # GMapping default (off); turtlebot3_slam: 0.5
