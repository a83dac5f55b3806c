# The paper's exploration- and exploitation-driven reward R = alpha r1 + beta r2 + gamma r3
# (Zhao & Hwang 2024, §3.2, Eqs. 16-19, Algorithms 1-2): eeslam.env.reward.BeeReward.
# The paper gives no values for the weights, r_mapdone, r_crash, tau, rho or dis_min: ours are
# below; every choice is in docs/ASSUMPTIONS.md, "DDPG agent and BEE reward".
name: bee
_target_: eeslam.env.reward.BeeReward
alpha: 100.0               # weight of r1 (completeness gain is a fraction, ~1e-3 per step)
beta: 1.0                  # weight of r2 (exploration)
gamma: 1.0                 # weight of r3 (exploitation)
alpha_exploit: null        # weights once M >= explore_threshold (null: same as above)
beta_exploit: null
gamma_exploit: null        # a negative value rewards revisits in the exploitation phase instead
r_mapdone: 0.1             # paid once per episode when M first reaches map_done_threshold (x alpha = +10)
r_crash: -0.1              # on collision, takes precedence over r_mapdone (x alpha = -10, see ASSUMPTIONS)
map_done_threshold: 0.95   # §3.2.1: "we set the M_c threshold to 95 %"
explore_threshold: 0.95    # exploration -> exploitation phase boundary
shaping_until: 0.96        # Algorithms 1-2 loop "while M_c <= 96 %": r2 = r3 = 0 above it
tau: 0.5                   # r2 factor, tau in (0, 1)
rho: 0.5                   # r3 factor, rho in (0, 1)
dis_min_m: 0.3             # Algorithm 2 revisit radius (m)
exclude_recent_steps: 10   # the last 10 path points (2 s) are not "earlier" points
heading_source: action     # theta = omega_{t-1} * dt (Algorithm 1 line 14) | pose (yaw change)
w_max_rad_s: 2.84          # scales the normalised omega (TurtleBot3 Burger, conf/sim)
tolerance_beams: 0         # 0: only the beam nearest theta decides (0 + theta) in N
too_close: blocked         # a beam nearer than the lidar minimum (0.12 m) is not in N (the LDS-01
                           # driver reports it as 0, not inf); open: v10's training reward
