"""Graph SLAM in a layout of identical lanes (the serpentine Env-1 candidate of issue #18: Env-1
v3 with two cabinets): the loop search's window of a few pose standard deviations keeps the
neighbouring lane out, where the fixed 3 m window closed loops one lane (1 m) off."""

from __future__ import annotations

import numpy as np

from eeslam.bench.slam_mc import record_mc
from eeslam.cli.slam_bench import build_backend
from eeslam.metrics.trajectory import trajectory_error
from eeslam.slam.replay import replay


def test_sigma_window_keeps_aliased_lanes_out_of_the_loop_closures() -> None:
    run = record_mc("env1", 0, ("env.plan=env1_serpentine",))
    truth = run.true_trajectory()
    shipped, _ = replay(build_backend("graph"), run)
    fixed, _ = replay(build_backend("graph", {"loop_search.window_sigmas": 0.0}), run)
    ape_shipped = trajectory_error(truth, shipped).ape_rmse_m
    ape_fixed = trajectory_error(truth, fixed).ape_rmse_m
    assert ape_fixed > 0.5 and ape_shipped < 0.1, (ape_shipped, ape_fixed)
    assert np.isfinite(shipped[:, 1:]).all()
