# @package _global_
# Table row "Ours": agent `ddpg_bee` on the SLAM backend the paper paired it with (`graph`).
# Command-line `agent=...` / `slam=...` still win, which is how a method is crossed with
# another backend.
defaults:
  - override /agent: ddpg_bee
  - override /slam: graph
