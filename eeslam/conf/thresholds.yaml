# Bounds of the CI regression gate (`eeslam-check RESULTS_DIR`): experiment -> env -> method ->
# metric (a dotted path into metrics.json) -> {min, max}. "*" matches any env / method; a more
# specific entry replaces a wildcard one for the same metric. Every (env, method) named here must
# have a finished run. The bounds are regression guards placed with a margin around the values
# this harness measured (noted beside them, 2026-12-13, shipped checkpoints), never the paper's
# numbers. Cost is the `printed` formula (E = 0.5 L + T, A = M * area), in J/m^2. `ssim` is the
# scoring stage's: against the MC run of the same env and seed, [0, 1] intensities (re-measured
# 2026-12-17 when scoring became its own stage: FD 0.940, DDS 0.918, Ours 0.877).
experiments:
  ci:                                  # conf/experiment/ci.yaml: Env-1 v1 layout (env1_v1),
                                       # seed 0, oracle mapping (no-return beams clear 3.5 m)
    "*":
      "*":
        collided: {max: 0}
    env1_v1:
      MC:                              # measured: M 0.995, SSIM 1 (own reference), cost 11.3
        completeness: {min: 0.97}
        ssim: {min: 0.999}
        cost_j_per_m2.printed: {max: 20.0}
      FD:                              # measured: M 0.992, SSIM 0.94, cost 1.2
        completeness: {min: 0.95}
        ssim: {min: 0.85}
        cost_j_per_m2.printed: {max: 6.0}
      DDS:                             # measured 2026-12-17, the 10^6-step checkpoint (step 500k):
        completeness: {min: 0.90}      # M 0.951, stops at its 95 % rule (map_done) at 66 s, no
        ssim: {min: 0.78}              # collision; SSIM 0.837 (the map it stops with); cost 3.3
        cost_j_per_m2.printed: {max: 10.0}
      Ours:                            # measured: M 0.897, SSIM 0.89, cost 15.4; step limit (300 s)
        completeness: {min: 0.85}      # (shipped DDPG/TD3 checkpoint v10, 10^6 steps, 1172 episodes)
        ssim: {min: 0.85}
        cost_j_per_m2.printed: {max: 20.0}
      OursGoal:                        # measured 2026-12-20 (seed 1 of the variant, goal 4·10⁴;
        completeness: {min: 0.95}      # its README): M 0.990, exploit_done at 27 s, SSIM 0.93, cost 1.4
        ssim: {min: 0.85}
        cost_j_per_m2.printed: {max: 6.0}
  paper:                               # coarse sanity bounds for `eeslam-check results/paper`
    "*":
      "*":
        completeness: {min: 0.5}
        cost_j_per_m2.printed: {max: 100.0}
      MC:
        completeness: {min: 0.9}
        ssim: {min: 0.999}
