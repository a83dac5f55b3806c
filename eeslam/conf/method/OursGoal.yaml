# @package _global_
# Table row "OursGoal": the hierarchical variant `ddpg_bee_goal` (NOT the paper's method; issue
# #17 item 6) on the paper agent's backend (`graph`): the DDPG picks a goal every 2 s, a global
# planner and move_base drive to it. Command-line `agent=...` / `slam=...` still win.
defaults:
  - override /agent: ddpg_bee_goal
  - override /slam: graph
