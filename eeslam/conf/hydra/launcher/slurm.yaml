# SLURM cluster through the submitit plugin: one job per run, submitted from the login node.
# Override per cluster, e.g. `hydra.launcher.partition=cpu hydra.launcher.timeout_min=240`.
defaults:
  - submitit_slurm
timeout_min: 120
cpus_per_task: 1
tasks_per_node: 1
mem_gb: 4
nodes: 1
partition: null
array_parallelism: 64
submitit_folder: ${hydra.sweep.dir}/.submitit/%j
setup:
  - export NUMBA_NUM_THREADS=1 OMP_NUM_THREADS=1 MPLBACKEND=Agg
