# Top-level config of `eeslam-run` (one episode). Every group file is a `_target_` node that
# eeslam.factory instantiates with hydra.utils.instantiate; YAML holds values, never logic.
defaults:
  - env: env1
  - sim: turtlebot3_burger
  - slam: oracle
  - agent: frontier
  - reward: completeness
  # `method=MC|FD|DDS|Ours` picks an agent *and* the SLAM backend the paper paired it with
  # (conf/method/); `agent=... slam=...` given on the command line still win.
  - method: none
  - _self_

seed: 0                  # seeds the run (world start choice, noise, policy); 0 is a seed like any other
max_steps: 6000          # hard bound of the episode loop (control steps), whatever the policy does
map_done_threshold: null # completeness in [0, 1] that ends the episode (null: the policy decides)
experiment_name: adhoc   # results/<experiment_name>/...; set by conf/experiment/*.yaml
method: ${agent.method}  # the table row name (MC, FD, DDS, Ours); names the run folder
results_root: results    # root folder of every run folder
progress: true           # tqdm bar over the episode's steps
figure: true             # map_trajectory.png (+ .pdf) in the run folder
video: false             # episode.mp4 of map + robot + scan in the run folder (eeslam.video)
video_every_steps: 5     # one video frame every this many control steps
video_fps: 10            # frames per second of the video
video_format: mp4        # mp4 (H.264, imageio-ffmpeg) | gif
force: false             # re-run a finished run folder (even one with other settings)
torch_threads: 1         # torch CPU threads of a learned policy
env_class: eeslam.env.active_slam_env.ActiveSlamEnv  # the class build_env constructs

hydra:
  # A run's folder is named by its settings (eeslam/identity.py): <env>/<method>/<variant>/seed=k,
  # where <variant> is the readable overrides (Hydra's override_dirname less the place keys) and
  # a stable key of the resolved settings, so a sweep over any key gives one folder per value.
  run:
    dir: ${results_root}/${experiment_name}/${env.name}/${method}/${eeslam_variant:${hydra:job.override_dirname}}/seed=${seed}
  sweep:
    dir: ${results_root}/${experiment_name}
    subdir: ${env.name}/${method}/${eeslam_variant:${hydra:job.override_dirname}}/seed=${seed}
  job:
    chdir: false
    config:
      override_dirname:
        exclude_keys: [env, method, seed, experiment, +experiment, experiment_name, results_root,
                       progress, figure, force, video, video_every_steps, video_fps,
                       video_format]
  callbacks:
    score:
      _target_: eeslam.cli.callbacks.ScoreAfterMultirun
