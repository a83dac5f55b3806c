# Top-level config of `eeslam-train` (one training run). Same groups as conf/config.yaml; the
# paper trains its agent in Env-2 with Cartographer: we train with the oracle mapper (ground-truth
# poses, docs/ASSUMPTIONS.md) for speed, and evaluate with any backend.
defaults:
  - env: env2
  - sim: turtlebot3_burger
  - slam: oracle
  - agent: ddpg_bee
  - reward: bee
  - _self_

seed: 0
run_dir: null              # null: Hydra's run dir below
experiment: train
method: ${agent.method}

hydra:
  run:
    dir: results/train/${agent.name}/seed=${seed}
  sweep:
    dir: results/train
    subdir: ${agent.name}/seed=${seed}
  job:
    chdir: false
