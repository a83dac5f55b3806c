# Any map file as a world: `eeslam-run env=map env.path=FILE` where FILE is a ROS map_server
# YAML (+PGM), a HouseExpo JSON, a TurtleBot3 geometry JSON (../shared/data/turtlebot3_worlds/
# geometry/) or an eeslam plan JSON. The kind is detected from the extension and the content.
_target_: eeslam.world.load.file_world
name: map                 # run-folder name; override with env.name=<stem> to keep runs apart
path: ???                 # the map file (required)
resolution_m: 0.05        # raster cell size for vector files (m); map_server maps keep theirs
margin_m: 0.25            # free border around vector plans (m)
start: null               # [x_m, y_m, yaw_rad]; null: chosen in reachable free space from seed
start_clearance_m: 0.2    # required distance from the start to the nearest obstacle (m)
seed: 0                   # seeds the start choice (set env.seed=K; not the run seed)
occupied_min_value: 50    # map_server maps: cells >= this (and unknown -1) are obstacles
