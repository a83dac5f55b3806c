# @package _global_
# Table row "FD": agent `frontier` on the SLAM backend the paper paired it with (`rbpf`).
# Command-line `agent=...` / `slam=...` still win, which is how a method is crossed with
# another backend.
defaults:
  - override /agent: frontier
  - override /slam: rbpf
