# @package _global_
# The paper's protocol (Zhao & Hwang 2024, §4): Env-1/2/3 x {MC, FD, DDS, Ours} x seeds, each
# method on the SLAM backend the paper paired it with (conf/method/: MC and Ours on graph SLAM,
# FD and DDS on the particle filter), plus OursGoal, the hierarchical variant of Ours (not the
# paper's method; its own row, on graph SLAM, issue #17). Ours' one run yields both of Table 4's rows
# (Explor/Exploit) through its per-phase metrics. One plain multirun on any launcher; every run
# stands alone and Table 3's map scores are computed after the last job (eeslam-score):
#
#   eeslam-run -m +experiment=paper seed=0,1,2           # what `make tables SEEDS=3` runs
#
# Crossings are overrides, written to their own experiment folder, e.g. every method on graph
# SLAM:   eeslam-run -m +experiment=paper slam=graph experiment_name=paper_graph
# or another world:   ... env=map env.path=../shared/data/<map>.yaml env.name=<stem>
defaults:
  - override /hydra/launcher: local

experiment_name: paper

# --- Run protocol (issue #18; docs/ASSUMPTIONS.md "Run protocol") ---------------------------
# An episode ends at the first of: a collision (sim.collision_rule), the method's own stop rule
# (MC `route_done`: the end of its one coverage lap; FD `no_frontier`: no reachable frontier
# left that is not blacklisted; Ours and OursGoal `exploit_done`: 95 % completeness starts exploitation, which
# ends at 99 % or after 1,000 exploitation steps; DDS: 95 % completeness or a completeness plateau, agent.stop), or `max_steps`.
# Time is simulated time: steps x sim.dt_s (0.2 s), never wall-clock.
max_steps: 9000           # 1800 s simulated: above every Table 4 time (max 1489 s, MC in Env-3)
map_done_threshold: null  # no completeness cut-off imposed from outside the methods
# ---------------------------------------------------------------------------------------------

hydra:
  sweeper:
    params:
      method: MC,FD,DDS,Ours,OursGoal
      env: env1,env2,env3
      seed: 0               # `seed=0,1,2` (or the sweep driver's --seeds 3) for more
