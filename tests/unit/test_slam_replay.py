"""eeslam.slam.replay: a recorded run replays through a backend exactly as it ran in the loop."""

from __future__ import annotations

import numpy as np

from eeslam.env.active_slam_env import ActiveSlamEnv
from eeslam.sim.testing import box_room_world
from eeslam.slam.graph import GraphSlam
from eeslam.slam.replay import RecordingSlam, replay


def _drive(slam: RecordingSlam, n: int = 120) -> ActiveSlamEnv:
    env = ActiveSlamEnv(box_room_world(4.0, 3.0), slam=slam)
    env.reset(seed=3)
    acts = np.random.default_rng(0).uniform([0.0, -0.6], [0.4, 0.6], (n, 2)).astype(np.float32)
    for a in acts:  # the actions never depend on the estimate, as MC's
        _obs, _r, terminated, truncated, _info = env.step(a)
        if terminated or truncated:
            break
    return env


def test_replay_equals_the_closed_loop_run_and_itself() -> None:
    rec = RecordingSlam(GraphSlam())
    _drive(rec)
    run = rec.recorded()
    closed = rec.trajectory()
    assert len(run.inputs) == closed.shape[0] > 20
    again, cpu_s = replay(GraphSlam(), run)
    assert cpu_s >= 0.0
    np.testing.assert_array_equal(again, closed)
    np.testing.assert_array_equal(replay(GraphSlam(), run)[0], closed)
    truth = run.true_trajectory()
    assert truth.shape == closed.shape
    np.testing.assert_array_equal(truth[:, 0], closed[:, 0])


def test_the_recording_delegates_and_keeps_the_generator_before_use() -> None:
    rec = RecordingSlam(GraphSlam())
    env = _drive(rec, n=10)
    assert rec.pose == rec.inner.pose and rec.occupancy() is rec.inner.occupancy()
    run = rec.recorded()
    first = run.rng.integers(0, 2**31)
    assert rec.recorded().rng.integers(0, 2**31) == first  # each call hands out a fresh copy
    assert env.slam is rec
