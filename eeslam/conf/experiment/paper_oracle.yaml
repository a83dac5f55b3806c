# @package _global_
# The paper's protocol with every method on ground-truth-pose mapping (slam=oracle): the same
# worlds, methods, seeds and step cap as `paper`, written to results/paper_oracle/. It isolates
# the policies from SLAM error (Table 4's path, time and completeness; Table 3 then compares
# each method's map with the MC map under perfect poses) and runs in minutes where the paired
# SLAM backends take far longer on 2 cores (README, "Sweeps and launchers").
#   make tables EXPERIMENT=paper_oracle      or   eeslam-run -m +experiment=paper_oracle
defaults:
  - paper

experiment_name: paper_oracle

hydra:
  sweeper:
    params:
      slam: oracle          # a sweep parameter wins over each method's paired backend
