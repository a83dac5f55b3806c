# A generated floor plan (eeslam.world.generate: rooms off a corridor, doors >= 0.7 m, furniture;
# docs/ASSUMPTIONS.md "Generated floor plans"): `eeslam-run env=generated env.seed=K env.area_m2=A`.
# Same (area_m2, seed, layout) => the same plan and start on every machine.
_target_: eeslam.world.generate.generated_world
name: gen_a${.area_m2}_s${.seed}  # run-folder name, unique per plan
area_m2: 60                # outline L x W (m^2), in [20, 150]
seed: 0                    # seeds the layout and the start pose
resolution_m: 0.05         # raster cell size (m)
margin_m: 0.25             # free border kept outside the outer walls (m)
start_clearance_m: 0.2     # a start is at least this far from any obstacle (m)
robot_radius_m: ${sim.robot_radius_m}  # footprint of the reachability guarantee
layout: {}                 # overrides of eeslam.world.generate.LayoutConfig fields
