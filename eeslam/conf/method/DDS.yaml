# @package _global_
# Table row "DDS": agent `d3qn_dopt` on the SLAM backend the paper paired it with (`rbpf`).
# Command-line `agent=...` / `slam=...` still win, which is how a method is crossed with
# another backend.
defaults:
  - override /agent: d3qn_dopt
  - override /slam: rbpf
