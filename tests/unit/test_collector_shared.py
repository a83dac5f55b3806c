"""The worker collector's shared-memory transfer gives the inline path's observations."""

from __future__ import annotations

import numpy as np
import pytest

from eeslam.agents.toy_env import ToyVecEnv
from eeslam.env.vector import BatchActiveSlamEnv
from eeslam.sim.testing import box_room_world
from eeslam.training.collector import SharedObs, WorkerEnvs


def _acts(n: int, steps: int, seed: int) -> list[np.ndarray]:
    rng = np.random.default_rng(seed)
    return [np.stack([rng.uniform(0, 1, n), rng.uniform(-1, 1, n)], 1).astype(np.float32)
            for _ in range(steps)]


def _same(a: object, b: object) -> None:
    """Equal values, recursively (tuples, dicts, arrays, object arrays)."""
    if isinstance(a, tuple):
        assert isinstance(b, tuple) and len(a) == len(b)
        for x, y in zip(a, b, strict=True):
            _same(x, y)
    elif isinstance(a, dict):
        assert isinstance(b, dict) and a.keys() == b.keys()
        for k in a:
            _same(a[k], b[k])
    elif isinstance(a, np.ndarray) and a.dtype == object:
        assert isinstance(b, np.ndarray) and a.shape == b.shape
        for x, y in zip(a, b, strict=True):
            _same(x, y)
    elif isinstance(a, np.ndarray):
        assert isinstance(b, np.ndarray) and a.dtype == b.dtype
        np.testing.assert_array_equal(a, b)
    else:
        assert a == b


@pytest.mark.parametrize("shared", [True, False])
def test_worker_steps_give_the_inline_results(shared: bool) -> None:
    world = box_room_world(4.0, 3.0)
    inline = BatchActiveSlamEnv(3, world, max_episode_steps=4)      # autoresets every 4 steps
    worker = WorkerEnvs(BatchActiveSlamEnv(3, world, max_episode_steps=4), shared_obs=shared)
    try:
        assert worker.uses_shared_memory is shared
        _same(inline.reset(seed=3), worker.reset(seed=3))
        ended = 0
        for a in _acts(3, 9, 1):
            out_inline, out_worker = inline.step(a), worker.step(a)
            ended += "final_obs" in out_inline[4]
            _same(out_inline, out_worker)
        assert ended >= 2                     # final observations crossed too
        _same(inline.reset(seed=[7, 8, 9]), worker.reset(seed=[7, 8, 9]))
    finally:
        worker.close()


def test_a_returned_observation_is_not_overwritten_by_the_next_step() -> None:
    worker = WorkerEnvs(BatchActiveSlamEnv(2, box_room_world(4.0, 3.0)))
    try:
        obs, _ = worker.reset(seed=0)
        kept = {k: v.copy() for k, v in obs.items()}
        worker.step(np.array([[1.0, 0.5], [1.0, -0.5]], dtype=np.float32))
        _same(kept, obs)
    finally:
        worker.close()


def test_envs_without_an_observation_space_use_the_pipe() -> None:
    worker = WorkerEnvs(ToyVecEnv(2))
    try:
        assert not worker.uses_shared_memory
        obs, _ = worker.reset(seed=0)
        assert obs["scan"].shape == (2, 180)
    finally:
        worker.close()


def test_shared_obs_refuses_what_does_not_fit() -> None:
    shared = SharedObs({"scan": ((2, 3), np.dtype(np.float32))})
    assert shared.fits({"scan": np.zeros((2, 3), np.float32)})
    assert not shared.fits({"scan": np.zeros((2, 3), np.float64)})
    assert not shared.fits({"scan": np.zeros((2, 3), np.float32), "map": np.zeros(1)})
    assert SharedObs.for_space(None, 2) is None
