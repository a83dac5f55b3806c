"""Training envs of the hierarchical variant: one step = one goal (issue #17, item 6).

:class:`GoalActiveSlamEnv` wraps an :class:`~eeslam.env.active_slam_env.ActiveSlamEnv`: its
action is a goal (:func:`~eeslam.agents.goal.driver.goal_point`), which the
:class:`~eeslam.agents.goal.driver.GoalDriver` drives to for up to ``decision_steps`` control
steps. The transition's reward is the sum of the BEE rewards of those control steps (the
paper's R per control step, unchanged), the episode ends as the inner env's does (collision,
map done, plateau, step limit in control steps), and ``info["control_steps"]`` says how many
control steps the goal took. The observation is built once per goal, at its end.

:class:`BatchGoalEnv` is the vector form the training harness steps (same-step autoreset, the
info layout of :class:`~eeslam.env.vector.BatchActiveSlamEnv`). One harness "env step" is one
goal here; the episode length and the step limit stay in control steps.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from eeslam.agents.goal.driver import GoalConfig, GoalDriver
from eeslam.env.active_slam_env import ActiveSlamEnv
from eeslam.env.vector import BatchActiveSlamEnv, SameStepBatch


class GoalActiveSlamEnv(gym.Env[dict[str, np.ndarray], np.ndarray]):
    """An :class:`ActiveSlamEnv` whose actions are goals (see module docstring)."""

    def __init__(self, env: ActiveSlamEnv, cfg: GoalConfig) -> None:
        super().__init__()
        self.env = env
        self.cfg = cfg
        self.driver = GoalDriver(cfg)
        self.observation_space = env.observation_space  # type: ignore[assignment]
        self.action_space = env.action_space
        self.sim_cfg = env.sim_cfg

    @property
    def map_done_threshold(self) -> float | None:
        return self.env.map_done_threshold

    @property
    def world(self) -> Any:
        return self.env.world

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None
              ) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        obs, info = self.env.reset(seed=seed, options=options)
        self.driver.reset()
        return obs, info

    def step(self, action: np.ndarray
             ) -> tuple[dict[str, np.ndarray], float, bool, bool, dict[str, Any]]:
        env = self.env
        self.driver.set_goal(np.asarray(action, dtype=np.float32), env.policy_input())
        total, n = 0.0, 0
        while True:
            a = self.driver.command(env.policy_input())
            _, r, terminated, truncated, info = env.consume(env.sim.step(a), a, observe=False)
            total, n = total + r, n + 1
            if terminated or truncated or self.driver.needs_goal():
                break
        info["control_steps"] = n
        return env.observe_now(), total, terminated, truncated, info


class BatchGoalEnv(SameStepBatch):
    """``GoalActiveSlamEnv`` over the copies of a :class:`BatchActiveSlamEnv` (shared world
    grids, one SLAM and reward copy per robot), stepped one after another."""

    def __init__(self, batch: BatchActiveSlamEnv, cfg: GoalConfig) -> None:
        self._adopt([GoalActiveSlamEnv(e, cfg) for e in batch.envs], batch.world)

    def step(self, actions: np.ndarray
             ) -> tuple[dict[str, np.ndarray], np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        acts = np.asarray(actions, dtype=np.float32).reshape(self.num_envs, 2)
        return self.finish([env.step(acts[i]) for i, env in enumerate(self.envs)])
