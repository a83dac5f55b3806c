name: nan_driver
method: Mine
_target_: standins.NanPolicy
obs:
  _target_: standins.StandinObs
