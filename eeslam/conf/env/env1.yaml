# Env-1 of Zhao & Hwang (2024), §4.1.1: our vector floor plan eeslam/world/plans/env1.json, v3
# (layout: docs/ASSUMPTIONS.md, "Worlds v3"; picture: docs/figures/env1.png; v2: env=env1_v2).
_target_: eeslam.world.load.plan_world
name: env1
plan: env1
resolution_m: 0.05        # raster cell size (m)
margin_m: 0.25            # free border kept outside the outer walls (m)
start: null               # [x_m, y_m, yaw_rad] overrides the plan's start pose
start_clearance_m: 0.2    # a start must be at least this far from any obstacle (m)
seed: 0                   # seeds the start choice (only used when no start is given)
# Declared calibration to Table 4 (docs/ASSUMPTIONS.md "MC: speed and laps", "Worlds v3"): MC's
# coverage settings here, chosen so that its one lap at 0.09 m/s drives about what the paper's
# operator drove (25.0 m, 230 s; 1.14 m/m^2). They travel with the world (World.calibration),
# where MC reads them; a world without this block keeps MC's defaults (2.5 m, 0.995, closed).
calibration:
  mc_view_range_m: 2.5        # MC's coverage.view_range_m when that is null
  mc_target_coverage: 0.98    # MC's coverage.target_coverage when null
  mc_return_to_start: false   # MC's coverage.return_to_start when null: a serpentine has no
                              # loop, and driving back doubles the lap (34 m, 382 s: out of band)
