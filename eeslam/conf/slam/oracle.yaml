# Ground-truth-pose log-odds mapping (eeslam.slam.oracle.OracleSlam; docs/ASSUMPTIONS.md "Simulator").
_target_: eeslam.slam.oracle.OracleSlam
mapping:
  _target_: eeslam.slam.mapping.LogOddsConfig
  p_hit: 0.7               # inverse sensor model: probability at a beam's end point
  p_miss: 0.4              # ... along the beam before it
  logodds_min: -4.0        # clamp
  logodds_max: 4.0
  occupied_thresh: 0.65    # map_server: p > this -> 100
  free_thresh: 0.196       # map_server: p < this -> 0
  insert_no_return: true   # no-return (+inf) beams clear free space, as graph/rbpf do ...
  no_return_range_m: null  # ... this far (null: the scan's range_max, 3.5 m = their min(5 m, range_max))
pose_std_m: 0.01           # reported covariance only; the pose is the ground truth
yaw_std_rad: 0.01
