# Local parallel sweeps on this machine (the paper experiment's default): the joblib plugin,
# one job per CPU core (`hydra.launcher.n_jobs=2` caps it), one run per dispatched task.
defaults:
  - joblib
n_jobs: -1
batch_size: 1
pre_dispatch: n_jobs
