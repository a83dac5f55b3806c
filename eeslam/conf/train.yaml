# Top-level config of `eeslam-train` (one training run). Same groups as conf/config.yaml; the
# paper trains its agent in Env-2 with Cartographer: we train with the oracle mapper (ground-truth
# poses, docs/ASSUMPTIONS.md) for speed, and evaluate with any backend.
defaults:
  - env: env2
  - sim: turtlebot3_burger
  - slam: oracle
  - agent: ddpg_bee
  - reward: bee
  - _self_

seed: 0
run_dir: null              # null: Hydra's run dir below
experiment: train
method: ${agent.method}

hydra:
  run:
    dir: results/train/${agent.name}/seed=${seed}
  sweep:
    dir: results/train
    subdir: ${agent.name}/seed=${seed}
  job:
    chdir: false

# Validation worlds of training (imported maps; never Env-1/2/3). A list of `env` nodes, so
# generated plans (`eeslam.world` generator, `env=generated`) plug in as more entries.
validation_worlds:
  - {_target_: eeslam.world.load.file_world, name: tb3_world,
     path: ../shared/data/turtlebot3_worlds/geometry/turtlebot3_world.geometry.json}
  - {_target_: eeslam.world.load.file_world, name: tb3_house,
     path: ../shared/data/turtlebot3_worlds/geometry/turtlebot3_house.geometry.json}
  - {_target_: eeslam.world.load.file_world, name: tb3_dqn_stage4,
     path: ../shared/data/turtlebot3_worlds/geometry/turtlebot3_dqn_stage4.geometry.json}
  - {_target_: eeslam.world.load.file_world, name: houseexpo_1451,
     path: ../shared/data/houseexpo_sample/house_expo_room_1451.json}
