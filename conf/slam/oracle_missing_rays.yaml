# The oracle mapper with the graph and rbpf backends' rule for no-return beams: free space is
# cleared 5 m along each (their `missing_ray_length_m`, Cartographer's missing_data_ray_length),
# so a policy trained on it sees the maps it will see on those backends (docs/ASSUMPTIONS.md,
# "Training runs" (7)). The shipped DDPG policy is trained with `slam=oracle_missing_rays`.
defaults:
  - oracle
  - _self_

mapping:
  insert_no_return: true
  no_return_range_m: 5.0
