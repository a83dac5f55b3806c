# @package _global_
# MC and FD over N generated floor plans (eeslam.world.generate; docs/ASSUMPTIONS.md "Generated
# floor plans"): 4 areas x 5 layout seeds = 20 plans, each its own env.name (gen_a<area>_s<seed>),
# one run seed, written to results/generated/<env.name>/<method>/<variant>/seed=0/ and scored
# after the last job; `eeslam-tables results/generated` tabulates every plan and method found.
#
#   eeslam-run -m +experiment=generated                       # oracle mapping (the default here)
#   eeslam-run -m +experiment=generated env.seed='range(0,10)' # more plans per area
#
# Mapping is the oracle by default (the sweep compares the planners over many plans; 40 runs on
# the paired particle-filter / graph backends cost ~1 h on 2 cores); `slam=rbpf` etc. override.
# The run protocol (stop rules, step cap, time) is the one of conf/experiment/paper.yaml.
defaults:
  - override /env: generated
  - override /hydra/launcher: local

experiment_name: generated
max_steps: 9000           # as the paper protocol: 1800 s simulated
progress: false
figure: false

hydra:
  sweeper:
    params:
      method: MC,FD
      env.area_m2: 30,60,90,120
      env.seed: range(0,5)
      seed: 0
      slam: oracle          # a sweep parameter wins over the method's paired backend
