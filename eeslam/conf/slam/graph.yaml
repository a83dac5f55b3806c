# Cartographer-style graph SLAM (Hess et al., ICRA 2016); see eeslam/slam/graph.py and
# docs/ASSUMPTIONS.md "## SLAM backends". One section per component, each the frozen record of
# eeslam/slam/graph_options.py (the single source of defaults: tests/unit/test_slam_options.py
# asserts this file equals them). Values only; instantiated by eeslam.factory.
_target_: eeslam.slam.graph.GraphSlam
range:
  max_range_m: 30.0             # beams beyond are treated as "no return"
  missing_ray_length_m: 5.0     # free space cleared along no-return beams
  voxel_filter_m: 0.05          # local matching points: one per voxel
submaps:
  resolution_m: 0.05
  scans_per_submap: 20          # scans in a finished submap (two active submaps overlap by half)
  hit_probability: 0.7          # Cartographer's 0.55/0.49 assume ~90 dense scans per submap;
  miss_probability: 0.45        # sparse logs need cells decided within a few scans (ASSUMPTIONS)
  min_probability: 0.12
  max_probability: 0.97
real_time_csm:                  # window = rest + per-metre/per-radian part of the odometry motion
  use_online_correlative_scan_matching: true   # false: refinement only (Cartographer's switch)
  linear_search_window_m: 0.15
  angular_search_window_deg: 10.0
  linear_window_per_m: 0.2
  angular_window_per_rad: 0.2
  angular_window_deg_per_m: 5.0
  max_linear_search_window_m: 0.6
  max_angular_search_window_deg: 30.0
  levels: 3
  translation_delta_cost_weight: 0.1   # Cartographer real-time CSM prior (tie-breaker)
  rotation_delta_cost_weight: 0.1
  unknown_probability: 0.12     # never-observed cells in the search (= min_probability, as Cartographer)
  # rotation weight raised to 1 / (scale x sigma), sigma = the increment's expected heading
  # error (per_rad |dth| + per_m d: Intel's odometry, measured); scale 0: fixed weight only
  rotation_sigma_per_rad: 0.05
  rotation_sigma_per_m: 0.075
  min_rotation_sigma_deg: 0.25
  rotation_sigma_scale: 10.0
  # Karto's smeared correlation grid (slam_toolbox: correlation_search_space_smear_deviation):
  # occupied cells spread by a Gaussian of sigma = rest + per-metre x travel (at most the max)
  # before the search; nil at the simulator's 5 Hz, a basin for sparse scans (ASSUMPTIONS)
  smear_deviation_m: 0.0
  smear_deviation_per_m: 0.08
  max_smear_deviation_m: 0.2
refinement:                     # Eq. (13) least squares (Cartographer 2D weights at 10 Hz)
  occupied_space_weight: 1.0
  translation_weight: 10.0
  rotation_weight: 40.0
  iterations: 15
  prior_reference_period_s: 0.1 # prior weights / sqrt(max(1, dt / this, d / distance below))
  prior_reference_distance_m: 0.0   # 0: the time term only
  unknown_probability: 0.5      # never-observed cells in the refinement: neutral, so a partial
                                # overlap is not pulled into known space (ASSUMPTIONS)
  arc_correction_fraction: 0.5  # translation prior turned by this x the CSM's heading fix
                                # (heading error accrues along the path); 0: Cartographer
divergence:
  max_refinement_exit_cells: 2.0   # refinement leaving the window: keep the CSM match
  max_refinement_exit_deg: 1.0
  min_score: 0.0                # CSM score below this: keep the odometry prediction
# Cartographer TRAJECTORY_BUILDER_2D.motion_filter defaults (5 s, 0.2 m, 1 deg; turtlebot3_lds_2d.lua
# sets 0.1 deg): a scan moved less than all three from the last node is scan-matched for tracking
# but adds no node and no submap insertion. Intel scans (~2.9 s apart) nearly always pass.
motion_filter:
  max_time_s: 5.0
  max_distance_m: 0.2
  max_angle_deg: 1.0
loop_search:
  every_n_nodes: 1              # every node is a loop-closure candidate ...
  sampling_ratio: 0.3           # ... sampled per submap (constraint_builder.sampling_ratio)
  max_searches_per_node: 3      # ours: at most this many submaps per node, oldest first (0: all)
  max_distance_m: 10.0          # search submaps within min(this, fraction x sensor range)
  max_distance_range_fraction: 0.5   # Cartographer: 15 m for a 30 m range
  linear_search_window_m: 3.0   # Cartographer 7 m; 3 m / 15 deg: issue #19 third pass (ASSUMPTIONS)
  angular_search_window_deg: 15.0  # Cartographer 30 deg; 30 admits false closures on sparse scans
  window_sigmas: 4.0            # window = this many pose std devs, clipped to [min, max]; 0: the
                                # fixed maximum (Cartographer); 4 keeps aliased lanes out (ASSUMPTIONS)
  min_linear_window_m: 0.3
  min_angular_window_deg: 5.0
  min_score: 0.6
  min_node_gap: 0               # skip submaps whose last node is this recent (0: search all)
  min_overlap: 0.0              # >0: search a submap only if this fraction of points lands in known cells
  levels: 7                     # branch-and-bound depth (pyramid built once per finished submap)
  shrink_to_fit: false          # true: Cartographer's ShrinkToFit (2x faster; worse in the sim, ASSUMPTIONS)
  voxel_filter_m: 0.1           # loop-closure points (the finer set if this leaves < 100)
  max_point_range_m: 5.0        # >0: drop loop points farther than this (fewer rotations)
  refine_unknown_probability: 0.12   # never-observed cells in the loop-closure refinement
  retry_after_m: 1.0            # >0: a failed submap is retried only after this much motion or a solve
# Cartographer's global constraint search (pose_graph.lua): off (0) by default, see ASSUMPTIONS.
global_search:
  sampling_ratio: 0.0
  after_n_seconds: 10.0
  min_score: 0.6
solver:
  optimise_every_n_nodes: 90    # POSE_GRAPH.optimize_every_n_nodes (Cartographer default)
  min_nodes_between_solves: 0   # >0: also solve this many nodes after a loop closure (0: Cartographer)
  local_sigmas: [0.02, 0.02, 0.01]   # m, m, rad: node-submap and node-node local constraints
  loop_sigmas: [0.01, 0.01, 0.005]   # loop closures stiffer than local (Cartographer weights them above)
  robust_loss: cauchy           # issue #19 sixth pass: bounded pull of aliased closures
  robust_k: 5.0
output:
  occupied_threshold: 0.55      # ROS output: p > this -> 100
  free_threshold: 0.45          # p < this -> 0, else -1
