"""Gymnasium first: ids registered by ``import eeslam``, parts by name, rendering, checkers."""

from __future__ import annotations

import warnings

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import eeslam  # noqa: F401  (registers the ids)
from eeslam.env.active_slam_env import ActiveSlamEnv
from eeslam.env.registration import ENV_ID, MAX_EPISODE_STEPS, registered_ids
from eeslam.env.reward import BeeReward
from eeslam.env.reward_base import CompletenessGainReward
from eeslam.env.vector import BatchActiveSlamEnv
from eeslam.errors import EeslamInputError
from eeslam.slam.oracle import OracleSlam

FAST_ID = "eeslam/ActiveSlam-Env1-Oracle-v0"
#: SB3 check_env warnings that do not matter here, with why: the map crop is a float32 image in
#: [0, 1] by design (paper Eq. 20; eeslam.sb3.extractor.MapScanExtractor reads it, SB3's CNN
#: normalisation is not used), and v in [0, 1] is the paper's action (the robot never reverses).
SB3_EXPECTED = ("observation map is an image but its `dtype` is (float32)",
                "observation space map is an image but the upper and lower bounds",
                "symmetric and normalized Box action space")


def test_import_registers_every_id_with_a_step_limit() -> None:
    ids = registered_ids()
    assert ENV_ID in ids and len(ids) == 11
    for env_id in ids:
        spec = gymnasium.spec(env_id)
        assert spec.max_episode_steps == MAX_EPISODE_STEPS
        assert spec.vector_entry_point is not None


def test_default_id_is_the_papers_task() -> None:
    kw = gymnasium.spec(ENV_ID).kwargs
    assert (kw["world"], kw["slam"], kw["reward"]) == ("env1", "graph", "bee")


def test_make_by_name() -> None:
    env = gymnasium.make(FAST_ID, world="env2", reward="completeness")
    base = env.unwrapped
    assert isinstance(base, ActiveSlamEnv) and base.world.name == "env2"
    assert isinstance(base.slam, OracleSlam)
    assert isinstance(base.reward_fn, CompletenessGainReward)
    assert isinstance(gymnasium.make(FAST_ID).unwrapped.reward_fn, BeeReward)


def test_unknown_name_is_an_input_error_naming_the_choices() -> None:
    with pytest.raises(EeslamInputError, match="slam.*known: graph, oracle, rbpf"):
        gymnasium.make(FAST_ID, slam="cartographer")
    with pytest.raises(EeslamInputError, match="render_mode"):
        gymnasium.make(FAST_ID, render_mode="ansi")


def test_gymnasium_and_sb3_checkers_pass() -> None:
    env = gymnasium.make(FAST_ID, render_mode="rgb_array").unwrapped
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env)
    sb3_checker = pytest.importorskip("stable_baselines3.common.env_checker")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        sb3_checker.check_env(gymnasium.make(FAST_ID), warn=True)
    other = [str(w.message) for w in caught
             if not any(e in str(w.message) for e in SB3_EXPECTED)]
    assert other == []


def test_rgb_array_render_shows_the_robot_moving() -> None:
    env = gymnasium.make(FAST_ID, render_mode="rgb_array")
    env.reset(seed=0)
    first = env.render()
    assert first.dtype == np.uint8 and first.ndim == 3 and first.shape[2] == 3
    assert first.shape[0] % 2 == 0 and first.shape[1] % 2 == 0
    for _ in range(10):
        env.step(np.array([1.0, 0.0], dtype=np.float32))
    later = env.render()
    assert later.shape == first.shape and not np.array_equal(first, later)


def test_make_vec_gives_the_batched_env() -> None:
    venv = gymnasium.make_vec(FAST_ID, num_envs=2, vectorization_mode="vector_entry_point",
                              world="env1")
    assert isinstance(venv, BatchActiveSlamEnv)
    obs, _ = venv.reset(seed=3)
    assert obs["map"].shape == (2, 1, 64, 64)
    _, rew, term, trunc, _ = venv.step(np.tile(np.array([0.5, 0.0], np.float32), (2, 1)))
    assert rew.shape == (2,) and term.shape == (2,) and trunc.shape == (2,)
