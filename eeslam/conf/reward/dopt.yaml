# DDS reward (Placed & Castellanos 2020): tanh(eta / D), D = exp(mean log eig(pose covariance)),
# -100 on collision (baselines.d3qn.reward.DOptimalityReward; docs/ASSUMPTIONS.md "Baselines").
name: dopt
_target_: baselines.d3qn.reward.DOptimalityReward
eta: 0.01
collision_reward: -100.0
eig_floor: 1.0e-12     # eigenvalue floor (a singular oracle covariance gives a finite D)
