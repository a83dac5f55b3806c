"""A tiny, fast stand-in for :class:`~eeslam.env.vector.BatchActiveSlamEnv` for DDPG tests.

A point robot in an empty square room of side ``room_m`` with the observation layout of the real
env (``"scan"`` (180,) ranges / range_max, ``"prev_action"`` (2,), ``"map"`` (1, C, C), all
float32) and its vector contract (Gymnasium autoreset mode SAME_STEP, ``info["final_obs"]`` an
object array holding the terminal observation of each finished environment). The reward is
``0.1·v − 0.05·|ω|`` and ``−1`` when the robot leaves the room (``terminated``); episodes are
truncated after ``max_episode_steps``. It exists to test the training machinery (learning,
truncation bootstrapping, resume) in seconds; it is not a world of the paper.
"""

from __future__ import annotations

from typing import Any

import numpy as np


class ToyVecEnv:
    """``num_envs`` point robots; ``step`` returns ``obs, reward, terminated, truncated, info``."""

    metadata: dict[str, Any] = {"autoreset_mode": "SAME_STEP"}

    def __init__(
        self,
        num_envs: int = 2,
        room_m: float = 6.0,
        max_episode_steps: int = 30,
        n_scan: int = 180,
        map_cells: int = 64,
        v_max_m_s: float = 0.5,
        w_max_rad_s: float = 2.0,
        dt_s: float = 0.2,
        range_max_m: float = 3.5,
    ) -> None:
        self.num_envs = int(num_envs)
        self.room_m, self.max_episode_steps = float(room_m), int(max_episode_steps)
        self.n_scan, self.map_cells = int(n_scan), int(map_cells)
        self.v_max, self.w_max, self.dt, self.range_max = v_max_m_s, w_max_rad_s, dt_s, range_max_m
        self.beam_rad = np.linspace(0.0, 2 * np.pi, n_scan, endpoint=False)
        self.pose = np.zeros((num_envs, 3))
        self.prev_action = np.zeros((num_envs, 2), dtype=np.float32)
        self.steps = np.zeros(num_envs, dtype=np.int64)
        self.np_random = np.random.default_rng(0)

    def _reset_rows(self, rows: np.ndarray) -> None:
        k = int(rows.shape[0])
        c = self.room_m / 2
        self.pose[rows, :2] = c + self.np_random.uniform(-0.3, 0.3, size=(k, 2))
        self.pose[rows, 2] = self.np_random.uniform(-np.pi, np.pi, size=k)
        self.prev_action[rows] = 0.0
        self.steps[rows] = 0

    def _obs(self) -> dict[str, np.ndarray]:
        x, y, yaw = (self.pose[:, i : i + 1] for i in range(3))
        ang = yaw + self.beam_rad[None, :]
        c, s = np.cos(ang), np.sin(ang)
        with np.errstate(divide="ignore", invalid="ignore"):
            tx = np.where(c > 0, (self.room_m - x) / c, np.where(c < 0, -x / c, np.inf))
            ty = np.where(s > 0, (self.room_m - y) / s, np.where(s < 0, -y / s, np.inf))
        r = np.minimum(np.minimum(tx, ty) / self.range_max, 1.0).astype(np.float32)
        m = np.full((self.num_envs, 1, self.map_cells, self.map_cells), 0.5, dtype=np.float32)
        return {"scan": r, "prev_action": self.prev_action.copy(), "map": m}

    def reset(self, seed: int | list[int] | None = None
              ) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        if seed is not None:
            self.np_random = np.random.default_rng(seed)
        self._reset_rows(np.arange(self.num_envs))
        return self._obs(), {}

    def step(self, actions: np.ndarray) -> tuple[dict[str, np.ndarray], np.ndarray, np.ndarray,
                                                 np.ndarray, dict[str, Any]]:
        a = np.clip(np.asarray(actions, dtype=np.float64), [0.0, -1.0], [1.0, 1.0])
        v, w = a[:, 0] * self.v_max, a[:, 1] * self.w_max
        self.pose[:, 2] += w * self.dt
        self.pose[:, 0] += v * self.dt * np.cos(self.pose[:, 2])
        self.pose[:, 1] += v * self.dt * np.sin(self.pose[:, 2])
        self.prev_action = a.astype(np.float32)
        self.steps += 1
        margin = 0.15
        out = np.asarray((self.pose[:, :2] < margin).any(axis=1)
                         | (self.pose[:, :2] > self.room_m - margin).any(axis=1), dtype=np.bool_)
        reward = np.where(out, -1.0, 0.1 * a[:, 0] - 0.05 * np.abs(a[:, 1]))
        terminated = out
        truncated = ~out & (self.steps >= self.max_episode_steps)
        obs = self._obs()
        comp = np.minimum(self.steps / 50.0, 1.0)   # a clock: 95 % at the 48th step
        info: dict[str, Any] = {"collided": out.copy(), "completeness": comp}
        done = terminated | truncated
        if done.any():
            final_obs = np.full(self.num_envs, None, dtype=object)
            term = np.full(self.num_envs, None, dtype=object)
            for i in np.flatnonzero(done):
                final_obs[i] = {k: v[i].copy() for k, v in obs.items()}
                term[i] = "collision" if terminated[i] else "step_limit"
            info["final_obs"] = final_obs
            info["final_info"] = {"termination": term, "_termination": done.copy(),
                                  "collided": out.copy(), "completeness": comp.copy()}
            self._reset_rows(np.flatnonzero(done))
            obs = self._obs()
        return obs, reward.astype(np.float32), terminated, truncated, info

    def close(self) -> None:
        return None
