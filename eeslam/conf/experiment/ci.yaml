# @package _global_
# The CI sweep of `make test`: Env-1 (its v1 layout, env1_v1), one seed, every method, ground-truth-pose (oracle) mapping
# and a short step cap, so that it finishes in a few minutes on 2 cores. Gated by
# `eeslam-check results/ci` against conf/thresholds.yaml (section `ci`). It tests the harness
# end to end (policies, env, recording, metrics) — not the SLAM backends, which have their own
# tests and benchmarks.
defaults:
  - override /hydra/launcher: local

experiment_name: ci
max_steps: 1500           # 300 s simulated
progress: false

hydra:
  sweeper:
    params:
      method: MC,FD,DDS,Ours,OursGoal
      env: env1_v1          # the v1 layout: the gate guards the harness, not the calibration
      seed: 0
      slam: oracle          # a sweep parameter wins over the method's paired backend
