"""``DdpgPolicy`` (agent=ddpg_bee): loads a checkpoint, acts in any world, labels the phases."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import torch
from hydra import compose, initialize_config_dir

from eeslam.agents.checkpoint import save_policy
from eeslam.agents.ddpg import Ddpg, DdpgConfig
from eeslam.agents.networks import NetConfig
from eeslam.agents.policy import DdpgPolicy
from eeslam.env.active_slam_env import ActiveSlamEnv
from eeslam.env.reward import BeeReward
from eeslam.errors import EeslamInputError
from eeslam.paths import REPO_ROOT
from eeslam.policy import Policy, PolicyInput
from eeslam.rollout import run_episode
from eeslam.sim.testing import box_room_world
from eeslam.types import Pose2D

torch.set_num_threads(1)
SMALL = DdpgConfig(net=NetConfig(hidden=32, map_features=16, conv_channels=(4, 8)))


@pytest.fixture()
def ckpt(tmp_path: Path) -> Path:
    path = tmp_path / "policy.pt"
    save_policy(path, Ddpg(SMALL, seed=0).actor, SMALL, {"global_step": 0})
    return path


def _inp(completeness: float, n_scan: int = 180, cells: int = 64) -> PolicyInput:
    obs = {"scan": np.ones(n_scan, np.float32), "prev_action": np.zeros(2, np.float32),
           "map": np.full((1, cells, cells), 0.5, np.float32)}
    return PolicyInput(obs=obs, scan=None, occupancy=None, pose_est=Pose2D(0, 0, 0),  # type: ignore[arg-type]
                       pose_cov=np.eye(3), t_s=0.0, completeness=completeness,
                       prev_action=np.zeros(2), dt_s=0.2, v_max_m_s=0.22, w_max_rad_s=2.84)


def test_policy_acts_in_a_tiny_world_with_the_bee_reward(ckpt: Path) -> None:
    policy = DdpgPolicy(checkpoint=str(ckpt))
    assert isinstance(policy, Policy)
    env = ActiveSlamEnv(box_room_world(3.0, 2.5), reward=BeeReward(), max_episode_steps=15)
    ep = run_episode(env, policy, np.random.default_rng(0), max_steps=15)
    assert 1 <= len(ep.steps) <= 15
    a = np.array([s.action for s in ep.steps])
    assert (a[:, 0] >= 0).all() and (a[:, 0] <= 1).all() and (np.abs(a[:, 1]) <= 1).all()
    phases = [s.phase for s in ep.steps]
    assert phases[0] == "explore" and set(phases) <= {"explore", "exploit"}
    assert "explore" not in phases[phases.index("exploit"):] if "exploit" in phases else True
    _obs, _r, _te, _tr, info = env.step(np.array([0.5, 0.0], np.float32))
    assert set(info["reward_terms"]) >= {"r1", "r2", "r3"}


def test_phases_and_stop_rule(ckpt: Path) -> None:
    p = DdpgPolicy(checkpoint=str(ckpt), explore_threshold=0.9, exploit_done_threshold=0.97,
                   exploit_max_steps=2)
    p.reset(None, np.random.default_rng(0))  # type: ignore[arg-type]
    assert p.act(_inp(0.5)).phase == "explore"
    d = p.act(_inp(0.92))
    assert d.phase == "exploit" and d.stop_reason is None
    assert p.act(_inp(0.89)).phase == "exploit"             # sticky
    assert p.act(_inp(0.93)).stop_reason == "exploit_done"  # 3rd exploit step > 2
    p.reset(None, np.random.default_rng(0))  # type: ignore[arg-type]
    assert p.act(_inp(0.98)).stop_reason == "exploit_done"  # complete enough


def test_observation_that_does_not_fit_names_file_and_field(ckpt: Path) -> None:
    p = DdpgPolicy(checkpoint=str(ckpt))
    with pytest.raises(EeslamInputError) as e:
        p.act(_inp(0.1, n_scan=90))
    assert e.value.field == "net.n_scan" and e.value.path == str(ckpt)
    with pytest.raises(EeslamInputError, match="map_cells"):
        p.act(_inp(0.1, cells=32))
    with pytest.raises(EeslamInputError, match="file not found"):
        DdpgPolicy(checkpoint=str(ckpt.parent / "nope.pt"))


def test_train_cli_runs_through_compose(tmp_path: Path) -> None:
    from eeslam.cli.train import run

    with initialize_config_dir(config_dir=str(REPO_ROOT / "eeslam" / "conf"), version_base="1.3"):
        overrides = [
            "env=env1", f"run_dir={tmp_path / 'run'}", "agent.train.num_envs=2",
            "agent.train.updates_per_env_step=0.25",
            "agent.train.total_env_steps=100", "agent.train.learning_starts=20",
            "agent.train.progress=false", "agent.train.buffer_size=1000",
            "agent.train.ddpg.net.hidden=32", f"agent.train.ship_dir={tmp_path / 'ship'}",
            "agent.train.validation=[]",   # no ../shared/data needed (a clone anywhere)
        ]
        cfg = compose("train", overrides=overrides)
    summary = run(cfg)
    # updates from env step 20 on at 0.25 per env step: 41 vector steps of 2 -> 20 updates
    assert summary["global_step"] == 100 and summary["updates"] == 20
    for name in ("policy.pt", "config.yaml", "train_log.csv", "training_curves.png",
                 "summary.json", "eval_log.csv"):
        assert (tmp_path / "ship" / name).is_file(), name
    policy = DdpgPolicy(checkpoint=str(tmp_path / "ship" / "policy.pt"))
    assert policy.cfg.net.hidden == 32
    # the same folder with another learning rate or world is refused, naming the keys
    for change, key in (("agent.train.ddpg.actor_lr=0.5", "actor_lr"), ("env=env2", "env.")):
        conf = str(REPO_ROOT / "eeslam" / "conf")
        with initialize_config_dir(config_dir=conf, version_base="1.3"):
            other = compose("train", overrides=[o for o in overrides if not o.startswith(
                change.split("=")[0] + "=")] + [change])
        with pytest.raises(EeslamInputError, match=f"{key}.*resume refused"):
            run(other)
