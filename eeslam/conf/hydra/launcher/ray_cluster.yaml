# An existing Ray cluster through the ray plugin (`pip install -e '.[ray]'`). `address: auto`
# joins the cluster this node belongs to; `hydra.launcher.ray.init.address=null` starts a local
# Ray instead (what the tests do). One CPU per run.
defaults:
  - ray
ray:
  init:
    address: auto
    include_dashboard: false
  remote:
    num_cpus: 1
