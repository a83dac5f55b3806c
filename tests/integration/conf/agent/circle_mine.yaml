name: circle_mine
method: Mine
_target_: standins.CirclePolicy
v: 0.6
w: 0.25
explore_steps: 30
stop_after: 45
sleep_s: 0.0
obs:
  _target_: standins.StandinObs
train:
  episodes: 3
