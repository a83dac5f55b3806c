# Cartographer-style graph SLAM (Hess et al., ICRA 2016); see eeslam/slam/graph.py and
# docs/ASSUMPTIONS.md "## SLAM backends (graph, rbpf)". Values only; instantiated by eeslam.factory.
_target_: eeslam.slam.graph.GraphSlam
resolution_m: 0.05            # submap cell size
max_range_m: 30.0             # beams beyond are treated as "no return"
missing_ray_length_m: 5.0     # free space cleared along no-return beams
scans_per_submap: 20          # scans in a finished submap (two active submaps overlap by half)
voxel_filter_m: 0.05          # local matching points: one per voxel
loop_voxel_filter_m: 0.1      # loop-closure points (the finer set if this leaves < 100)
hit_probability: 0.7          # Cartographer's 0.55/0.49 assume ~90 dense scans per submap;
miss_probability: 0.4         # sparse logs need cells decided within a few scans (ASSUMPTIONS)
min_probability: 0.12
max_probability: 0.97
csm_linear_window_m: 0.15     # real-time correlative scan matching window
csm_angular_window_deg: 10.0
csm_levels: 3
csm_translation_delta_cost_weight: 0.1   # Cartographer real-time CSM prior (tie-breaker)
csm_rotation_delta_cost_weight: 0.1
refine_occupied_weight: 1.0   # Eq. (13) least-squares weights (Cartographer 2D defaults)
refine_translation_weight: 10.0
refine_rotation_weight: 40.0
refine_iterations: 15
# Cartographer TRAJECTORY_BUILDER_2D.motion_filter defaults (5 s, 0.2 m, 1 deg; turtlebot3_lds_2d.lua
# sets 0.1 deg): a scan moved less than all three from the last node is scan-matched for tracking
# but adds no node and no submap insertion. Intel scans (~2.9 s apart) nearly always pass.
motion_filter_max_time_s: 5.0
motion_filter_max_distance_m: 0.2
motion_filter_max_angle_deg: 1.0
loop_search_every_n_nodes: 1  # every node is a loop-closure candidate ...
loop_sampling_ratio: 0.3      # ... sampled per submap (POSE_GRAPH.constraint_builder.sampling_ratio)
loop_max_searches_per_node: 3 # ours: at most this many (nearest) submaps per node (0: no cap)
loop_max_distance_m: 10.0     # search submaps within min(this, fraction x sensor range)
loop_max_distance_range_fraction: 0.5   # Cartographer: 15 m for a 30 m range
loop_linear_window_m: 5.0
loop_angular_window_deg: 30.0
loop_window_sigmas: 0.0       # >0: window = this many pose std devs, clipped to [min, max]
loop_min_linear_window_m: 0.3
loop_min_angular_window_deg: 5.0
loop_min_score: 0.55
loop_min_node_gap: 0          # skip submaps whose last node is this recent (0: search all)
loop_min_overlap: 0.0         # >0: search a submap only if this fraction of points lands in known cells
loop_levels: 7                # branch-and-bound depth
loop_shrink_to_fit: false     # true: Cartographer's ShrinkToFit for local loop searches (2x faster; worse in the sim, ASSUMPTIONS)
# Cartographer's global constraint search (POSE_GRAPH defaults, configuration_files/pose_graph.lua):
# once this long has passed since the last loop closure, finished submaps beyond the local search
# distance are matched in full (whole submap, all rotations) for this fraction of (node, submap)
# pairs, accepted above global_localization_min_score (docs/ASSUMPTIONS.md). Off (0) by default:
# Cartographer runs it only between trajectories not yet connected, never within one; on Intel it
# added nothing (0-1 of ~65 searches accepted) for +25 % CPU, and in multi-room sim worlds with
# 3.5 m range rooms matched at 90/180 deg scored 0.6-0.8. Cartographer's ratio is 0.003.
global_sampling_ratio: 0.0
global_constraint_search_after_n_seconds: 10.0
global_localization_min_score: 0.6
optimise_every_n_nodes: 90   # POSE_GRAPH.optimize_every_n_nodes (Cartographer default)
min_nodes_between_solves: 0  # >0: also solve this many nodes after a loop closure (0: Cartographer)
local_sigmas: [0.02, 0.02, 0.01]   # m, m, rad: node-submap and node-node local constraints
loop_sigmas: [0.05, 0.05, 0.02]
robust_loss: huber
robust_k: 1.345
occupied_threshold: 0.55      # ROS output: p > this -> 100
free_threshold: 0.45          # p < this -> 0, else -1
