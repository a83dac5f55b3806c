# The first (v1, before issue #18) layout of Env-3 of Zhao & Hwang (2024), §4.1.1: our vector floor plan eeslam/world/plans/env3_v1.json
# (layout: docs/ASSUMPTIONS.md, "Worlds"; picture: docs/figures/env3_v1.png).
_target_: eeslam.world.load.plan_world
name: env3_v1
plan: env3_v1
resolution_m: 0.05        # raster cell size (m)
margin_m: 0.25            # free border kept outside the outer walls (m)
start: null               # [x_m, y_m, yaw_rad] overrides the plan's start pose
start_clearance_m: 0.2    # a start must be at least this far from any obstacle (m)
seed: 0                   # seeds the start choice (only used when no start is given)
