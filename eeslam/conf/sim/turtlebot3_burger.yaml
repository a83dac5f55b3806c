# TurtleBot3 Burger with an LDS-01 lidar (eeslam.sim.simulator.SimConfig; docs/ASSUMPTIONS.md "Simulator").
_target_: eeslam.sim.simulator.SimConfig
v_max_m_s: 0.22            # paper action v in [0, 1] scaled to this
w_max_rad_s: 2.84          # paper action omega in [-1, 1] scaled to this
dt_s: 0.2                  # control period
robot_radius_m: 0.105      # footprint radius
n_beams: 360               # 1 degree apart, beam 0 straight ahead
range_min_m: 0.12
range_max_m: 3.5
range_noise_std_m: 0.01    # Gaussian range noise (standard deviation)
odom_alpha1: 0.005         # rot noise variance per rot^2 (rad^2/rad^2)
odom_alpha2: 0.0005        # rot noise variance per trans^2 (rad^2/m^2)
odom_alpha3: 0.002         # trans noise variance per trans^2 (m^2/m^2)
odom_alpha4: 0.0005        # trans noise variance per rot^2 (m^2/rad^2)
collision_rule: footprint  # footprint | min_range (the paper's rule: nearest obstacle < 0.12 m)
collision_min_range_m: 0.12
