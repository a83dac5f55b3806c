"""BatchActiveSlamEnv: SAME_STEP autoreset, equivalence with single envs, pickling."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

from eeslam.env.active_slam_env import ActiveSlamEnv
from eeslam.env.vector import BatchActiveSlamEnv, stack_infos
from eeslam.sim.testing import box_room_world


def _acts(n: int, k: int, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return rng.uniform([0.0, -1.0], [1.0, 1.0], (k, n, 2)).astype(np.float32)


def test_vector_matches_single_envs() -> None:
    world = box_room_world(4.0, 3.0)
    vec = BatchActiveSlamEnv(3, world, max_episode_steps=100)
    singles = [ActiveSlamEnv(world, max_episode_steps=100) for _ in range(3)]
    obs, _ = vec.reset(seed=5)
    assert obs["map"].shape == (3, 1, 64, 64) and obs["scan"].dtype == np.float32
    for i, e in enumerate(singles):
        o, _ = e.reset(seed=5 + i)
        assert np.array_equal(o["scan"], obs["scan"][i])
    for a in _acts(3, 8):
        obs, rew, te, tr, _ = vec.step(a)
        for i, e in enumerate(singles):
            o, r, t1, t2, _ = e.step(a[i])
            assert np.array_equal(o["scan"], obs["scan"][i]) and r == rew[i]
            assert np.array_equal(o["map"], obs["map"][i]) and (t1, t2) == (te[i], tr[i])


def test_same_step_autoreset() -> None:
    vec = BatchActiveSlamEnv(2, box_room_world(4.0, 3.0), max_episode_steps=3)
    vec.reset(seed=0)
    for k, a in enumerate(_acts(2, 3, 1)):
        obs, rew, te, tr, info = vec.step(a)
        if k < 2:
            assert not tr.any() and "final_obs" not in info
    assert tr.all() and not te.any()
    assert info["_final_obs"].all()
    final = info["final_obs"][0]
    assert np.array_equal(final["prev_action"], a[0])  # the terminal obs saw the last action
    assert np.array_equal(obs["prev_action"], np.zeros((2, 2), np.float32))  # already reset
    assert info["final_info"]["termination"][0] == "step_limit"
    assert all(e.steps == 0 for e in vec.envs)
    obs, *_ = vec.step(np.zeros((2, 2), np.float32))
    assert all(e.steps == 1 for e in vec.envs)


def test_vector_pickle_and_spaces() -> None:
    vec = BatchActiveSlamEnv(2, box_room_world(4.0, 3.0))
    obs, _ = vec.reset(seed=2)
    assert vec.observation_space.contains(obs)
    clone = pickle.loads(pickle.dumps(vec))
    a = _acts(2, 4, 3)
    for x in a:
        o1, r1, *_ = vec.step(x)
        o2, r2, *_ = clone.step(x)
        assert np.array_equal(o1["map"], o2["map"]) and np.array_equal(r1, r2)


def test_stack_infos_matches_gymnasium_add_info() -> None:
    vec = BatchActiveSlamEnv(3, box_room_world(4.0, 3.0), max_episode_steps=2)
    vec.reset(seed=0)
    infos = [{"a": 1.0, "p": (1, 2), "d": {"x": 2}}, {"a": 2.0, "arr": np.ones(2)},
             {"final_obs": {"scan": np.zeros(3)}, "final_info": {"t_s": 0.4}, "d": {"y": 1}}]
    want: dict = {}
    for i, info in enumerate(infos):
        want = vec._add_info(want, info, i)
    got = stack_infos(infos)

    def same(a, b) -> bool:  # type: ignore[no-untyped-def]
        if isinstance(a, dict):
            return set(a) == set(b) and all(same(a[k], b[k]) for k in a)
        if a.dtype == object:
            return all((x is None and y is None) or x is y for x, y in zip(a, b, strict=True))
        return a.dtype == b.dtype and np.array_equal(a, b)

    assert same(want, got)


def test_a_scan_only_observation_has_no_map_and_the_same_scan() -> None:
    from eeslam.env.observation import ObsConfig

    world = box_room_world(4.0, 3.0)
    full = BatchActiveSlamEnv(2, world, max_episode_steps=5)
    scan_only = BatchActiveSlamEnv(2, world, max_episode_steps=5,
                                   obs_cfg=ObsConfig(map_crop_cells=0))
    assert "map" not in scan_only.single_observation_space.spaces
    a, b = full.reset(seed=4)[0], scan_only.reset(seed=4)[0]
    for act in _acts(2, 7, 2):
        assert set(b) == {"scan", "prev_action"}
        for k in b:
            np.testing.assert_array_equal(a[k], b[k])
        (a, ra, *_), (b, rb, *_) = full.step(act), scan_only.step(act)
        np.testing.assert_array_equal(ra, rb)
    with pytest.raises(ValueError, match="map_crop_cells"):
        ObsConfig(map_crop_cells=0, map_channels=("free",))
