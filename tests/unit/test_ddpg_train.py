"""The DDPG training loop: truncation bootstrapping, resume = uninterrupted run, learning."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import torch

from eeslam.agents.checkpoint import load_policy
from eeslam.agents.ddpg import DdpgConfig
from eeslam.agents.loop import TrainConfig, episode_end, final_observation, train_loop
from eeslam.agents.networks import NetConfig
from eeslam.agents.plots import plot_collision_rate, window_collision_rate
from eeslam.agents.toy_env import ToyVecEnv
from eeslam.errors import EeslamInputError

torch.set_num_threads(1)
SMALL = DdpgConfig(net=NetConfig(hidden=32, map_features=16, conv_channels=(4, 8)),
                   tau=0.02, actor_lr=1e-3, critic_lr=1e-3)
SMALL_TD3 = replace(SMALL, twin_critic=True, policy_delay=2, target_noise_std=0.2)


def _tcfg(**kw: object) -> TrainConfig:
    base = dict(total_env_steps=240, num_envs=2, learning_starts=60, buffer_size=2000,
                checkpoint_every_steps=80, collision_window=5, progress=False, seed=3)
    base.update(kw)
    return TrainConfig(**base)  # type: ignore[arg-type]


def test_toy_env_final_obs_and_episode_end() -> None:
    env = ToyVecEnv(num_envs=2, room_m=1.0, max_episode_steps=10)
    env.reset(seed=0)
    seen: dict[int, tuple[str, bool, float]] = {}
    for _ in range(10):
        _obs, _r, term, trunc, info = env.step(np.array([[1.0, 0.0], [0.0, 0.0]], np.float32))
        for i in np.flatnonzero(term | trunc):
            if int(i) not in seen:
                seen[int(i)] = episode_end(info, int(i), bool(term[i]))
                assert final_observation(info, int(i))["scan"].shape == (180,)
    assert seen[0][:2] == ("collision", True)       # drove out of a 1 m room
    assert seen[1][:2] == ("step_limit", False)     # stood still


def test_truncated_transitions_are_stored_as_non_terminal_with_final_obs(tmp_path: Path) -> None:
    out = tmp_path / "run"
    s = train_loop(ToyVecEnv(2, room_m=50.0, max_episode_steps=5), SMALL,
                   _tcfg(total_env_steps=20, learning_starts=1000), out)
    assert s["episodes"] == 4 and s["collision_rate_cum"] == 0.0
    rb = torch.load(out / "resume.pt", weights_only=False)["replay"]
    assert rb["size"] == 20 and not rb["terminated"].any()       # truncation != termination
    # s' of every transition, step-limit ones included, is the obs after the action (its
    # prev_action is that action), never the reset obs (prev_action 0)
    stored = np.asarray(rb["next_obs"]["prev_action"], dtype=np.float32)
    assert np.allclose(stored, np.asarray(rb["actions"]), atol=1e-3)
    assert np.abs(stored).min() > 0.0
    df = pd.read_csv(out / "train_log.csv")
    assert (df["termination"] == "step_limit").all() and (df["length"] == 5).all()


@pytest.mark.parametrize("cfg", [SMALL, SMALL_TD3], ids=["ddpg", "td3"])
def test_resume_reproduces_the_uninterrupted_run(tmp_path: Path, cfg: DdpgConfig) -> None:
    full = train_loop(ToyVecEnv(2, room_m=3.0), cfg, _tcfg(), tmp_path / "a")
    part = train_loop(ToyVecEnv(2, room_m=3.0), cfg, _tcfg(), tmp_path / "b", stop_at_step=120)
    assert part["global_step"] == 120 and not part["finished"]
    rest = train_loop(ToyVecEnv(2, room_m=3.0), cfg, _tcfg(), tmp_path / "b")
    assert rest["finished"] and rest["global_step"] == full["global_step"] == 240
    a = pd.read_csv(tmp_path / "a" / "train_log.csv").drop(columns="wall_s")
    b = pd.read_csv(tmp_path / "b" / "train_log.csv").drop(columns="wall_s")
    assert len(a) > 5
    pd.testing.assert_frame_equal(a, b)
    wa, _, _ = load_policy(tmp_path / "a" / "policy.pt")
    wb, _, _ = load_policy(tmp_path / "b" / "policy.pt")
    for k, v in wa.state_dict().items():
        assert torch.equal(v, wb.state_dict()[k]), k
    png = plot_collision_rate(tmp_path / "a" / "train_log.csv", tmp_path / "c.png", 5)
    assert png.stat().st_size > 1000


def test_resume_with_other_networks_is_a_clear_error(tmp_path: Path) -> None:
    train_loop(ToyVecEnv(2, room_m=3.0), SMALL, _tcfg(), tmp_path / "a", stop_at_step=80)
    with pytest.raises(EeslamInputError, match="resume.pt.*agent"):
        train_loop(ToyVecEnv(2, room_m=3.0), SMALL_TD3, _tcfg(), tmp_path / "a")


def test_window_collision_rate() -> None:
    r = window_collision_rate(np.array([1, 0, 1, 1, 0]), 2)
    assert r.tolist() == pytest.approx([1.0, 0.5, 0.5, 1.0, 0.5])


@pytest.mark.parametrize("cfg", [SMALL, SMALL_TD3], ids=["ddpg", "td3"])
def test_short_training_improves_the_return(tmp_path: Path, cfg: DdpgConfig) -> None:
    env = ToyVecEnv(4, room_m=20.0, max_episode_steps=20)
    s = train_loop(env, cfg, _tcfg(total_env_steps=1600, num_envs=4, learning_starts=160,
                                     checkpoint_every_steps=10_000, seed=0), tmp_path / "r")
    df = pd.read_csv(tmp_path / "r" / "train_log.csv")
    assert s["episodes"] == len(df) == 80
    first, last = df["return"][:8].mean(), df["return"][-12:].mean()
    assert last > first + 0.3, (first, last)      # optimum 2.0, uniform random ~0.5


@pytest.mark.slow
def test_same_seed_same_curve_on_the_real_env(tmp_path: Path) -> None:
    from eeslam.env.reward import BeeReward
    from eeslam.env.vector import BatchActiveSlamEnv
    from eeslam.sim.testing import box_room_world

    world = box_room_world(3.0, 2.5)
    logs, weights = [], []
    for k in range(2):
        envs = BatchActiveSlamEnv(2, world, reward=BeeReward(), max_episode_steps=60)
        train_loop(envs, DdpgConfig(), _tcfg(total_env_steps=300, learning_starts=100,
                                             checkpoint_every_steps=10**9, seed=5),
                   tmp_path / str(k))
        logs.append(pd.read_csv(tmp_path / str(k) / "train_log.csv").drop(columns="wall_s"))
        weights.append(load_policy(tmp_path / str(k) / "policy.pt")[0].state_dict())
    assert len(logs[0]) >= 2
    pd.testing.assert_frame_equal(logs[0], logs[1])
    for key, v in weights[0].items():
        assert torch.equal(v, weights[1][key]), key


def test_flushing_subnormals_restores_the_setting() -> None:
    from eeslam.agents.loop import flushing_subnormals, subnormals_flushed

    assert not subnormals_flushed()
    with flushing_subnormals():
        assert subnormals_flushed()
    assert not subnormals_flushed()      # hypothesis and numerics tests need subnormals back
