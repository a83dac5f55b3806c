"""The hierarchical variant (agent=ddpg_bee_goal): goals, snapping, the macro env, the policy."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import torch

from eeslam.agents.checkpoint import save_policy
from eeslam.agents.ddpg import Ddpg, DdpgConfig
from eeslam.agents.goal.driver import GoalConfig, goal_config_of, goal_point, snap_goal
from eeslam.agents.goal.env import BatchGoalEnv, GoalActiveSlamEnv
from eeslam.agents.goal.policy import GoalDdpgPolicy
from eeslam.agents.networks import NetConfig
from eeslam.env.active_slam_env import ActiveSlamEnv
from eeslam.env.reward import BeeReward
from eeslam.env.vector import BatchActiveSlamEnv
from eeslam.errors import EeslamInputError
from eeslam.factory import compose_config
from eeslam.policy import Policy
from eeslam.sim.testing import box_room_world
from eeslam.training.run import goal_config
from eeslam.types import GridSpec, Pose2D

torch.set_num_threads(1)
SMALL = DdpgConfig(net=NetConfig(hidden=32, map_features=16, conv_channels=(4, 8)))
CFG = goal_config_of(compose_config(["agent=ddpg_bee_goal"], "train").agent.goal)


@pytest.fixture()
def ckpt(tmp_path: Path) -> Path:
    path = tmp_path / "policy.pt"
    save_policy(path, Ddpg(SMALL, seed=1).actor, SMALL, {"global_step": 0})
    return path


def _env(steps: int = 400) -> ActiveSlamEnv:
    return ActiveSlamEnv(box_room_world(4.0, 3.0), reward=BeeReward(), max_episode_steps=steps)


def test_the_action_names_a_point_by_distance_and_bearing_from_the_pose() -> None:
    cfg = GoalConfig(goal_min_m=0.5, goal_max_m=4.0)
    pose = Pose2D(1.0, 2.0, math.pi / 2)
    assert goal_point(pose, np.array([0.0, 0.0]), cfg) == pytest.approx((1.0, 2.5))
    assert goal_point(pose, np.array([1.0, 0.5]), cfg) == pytest.approx((-3.0, 2.0))
    assert goal_point(pose, np.array([2.0, -3.0]), cfg) == pytest.approx((1.0, -2.0))  # clipped


def test_a_point_behind_a_wall_snaps_to_the_nearest_reachable_cell() -> None:
    spec = GridSpec(0.1, 0.0, 0.0, 40, 20)
    cost = np.ones((20, 40))
    cost[:, 20] = np.inf                                 # a wall at x = 2.0 m, no door
    cell, path = snap_goal(cost, spec, (10, 5), (3.05, 1.05))
    assert cell == (10, 19)                              # this side of the wall, same row
    assert tuple(path[0]) == (10, 5) and tuple(path[-1]) == cell
    cell, _ = snap_goal(cost, spec, (10, 5), (1.05, 0.35))
    assert cell == (3, 10)                               # a free point is its own cell
    walled = np.full((20, 40), np.inf)
    walled[10, 5] = 1.0
    assert snap_goal(walled, spec, (10, 5), (1.0, 1.0)) is None


def test_the_goal_config_refuses_unknown_keys_and_bad_values() -> None:
    with pytest.raises(EeslamInputError, match="agent.goal.move_base.dwa.bogus"):
        goal_config_of({"move_base": {"dwa": {"bogus": 1}}})
    with pytest.raises(EeslamInputError, match="agent.goal.decison_steps"):
        goal_config_of({"decison_steps": 5})
    with pytest.raises(EeslamInputError, match="agent.goal.decision_steps"):
        goal_config_of({"decision_steps": 0})
    with pytest.raises(EeslamInputError, match="goal_min_m"):
        goal_config_of({"goal_min_m": 5.0, "goal_max_m": 1.0})


def test_the_packaged_agent_builds_its_goal_settings() -> None:
    cfg = compose_config(["agent=ddpg_bee_goal"], "train")
    goal = goal_config(cfg)
    assert goal == CFG and goal.decision_steps == 10
    assert goal.move_base.rotate_to_goal_yaw is False
    assert goal.move_base.dwa.xy_goal_tolerance_m == 0.2
    assert goal.move_base.dwa.max_vel_x == 0.22           # the Burger's DWA otherwise
    assert goal_config(compose_config(["agent=ddpg_bee"], "train")) is None


def test_one_goal_is_one_to_decision_steps_control_steps() -> None:
    inner = _env()
    env = GoalActiveSlamEnv(inner, CFG)
    env.reset(seed=0)
    t_prev, rng = 0.0, np.random.default_rng(0)
    for _ in range(12):
        obs, _r, te, tr, info = env.step(np.array([rng.uniform(0, 1), rng.uniform(-1, 1)]))
        n = info["control_steps"]
        assert 1 <= n <= CFG.decision_steps
        assert info["t_s"] == pytest.approx(t_prev + n * inner.sim_cfg.dt_s)
        t_prev = info["t_s"]
        fresh = inner.observe_now()
        assert all(np.array_equal(obs[k], fresh[k]) for k in fresh)
        assert not te and not tr


def test_the_policy_drives_the_goals_of_the_training_env(ckpt: Path) -> None:
    """Evaluation (one control step per ``act``) and training (one goal per ``step``) share the
    low level: from the same state and actor, the same poses, and the goal's reward is the sum
    of its control steps' rewards."""
    policy = GoalDdpgPolicy(str(ckpt), goal=None)
    assert isinstance(policy, Policy)
    a_env, rewards, poses = _env(), [], []
    a_env.reset(seed=4)
    policy.reset(a_env.world, np.random.default_rng(0))
    for _ in range(60):
        d = policy.act(a_env.policy_input())
        _o, r, *_rest, info = a_env.step(d.action)
        rewards.append(r)
        poses.append(info["pose_true"])
    b = GoalActiveSlamEnv(_env(), goal_config_of(None))
    obs, _ = b.reset(seed=4)
    done = 0
    while done < 50:
        obs, r, _te, _tr, info = b.step(policy.actor_action(obs))
        n = info["control_steps"]
        assert info["pose_true"] == poses[done + n - 1]
        assert r == pytest.approx(sum(rewards[done:done + n]))
        done += n
    assert policy.driver.n_goals >= 5


def test_the_batch_resets_an_env_whose_episode_ended(tmp_path: Path) -> None:
    batch = BatchGoalEnv(BatchActiveSlamEnv(2, box_room_world(4.0, 3.0), max_episode_steps=25),
                         CFG)
    obs, _ = batch.reset(seed=0)
    assert obs["scan"].shape == (2, 180)
    ends = 0
    for _ in range(8):
        obs, _r, _te, trunc, info = batch.step(np.tile([[1.0, 0.0]], (2, 1)))
        ends += int(trunc.sum())
        for i in np.flatnonzero(trunc):
            assert info["_final_obs"][i] and info["final_info"]["termination"][i] == "step_limit"
    assert ends >= 2


def test_a_short_training_run_ships_a_policy_the_evaluation_loads(tmp_path: Path) -> None:
    from eeslam.training.run import train

    cfg = compose_config([
        "agent=ddpg_bee_goal", "env=generated", "env.area_m2=30", f"run_dir={tmp_path / 'run'}",
        "agent.train.total_env_steps=24", "agent.train.num_envs=2",
        "agent.train.learning_starts=8", "agent.train.checkpoint_every_steps=24",
        "agent.train.eval_every_steps=0", "agent.train.collector=inline",
        "agent.train.progress=false", "agent.train.max_episode_steps=60",
        "agent.train.worlds=null", "agent.train.buffer_size=100",
        "agent.train.ddpg.batch_size=4", "agent.train.ddpg.net.hidden=16",
        "agent.train.ddpg.net.map_features=8", "agent.train.ddpg.net.conv_channels=[2,4]",
        "validation_worlds=[]"], "train")
    summary: dict[str, Any] = train(cfg)
    assert summary["finished"] and summary["global_step"] == 24
    policy = GoalDdpgPolicy(str(tmp_path / "run" / "policy.pt"), goal=None)
    assert policy.cfg.net.map_channels == 5
