"""Tiny stand-ins (world, SLAM, env, policy) with the real contracts, so the runner, recorder and
sweep driver can be tested in milliseconds and independently of the real simulator and SLAM.

They are addressed from ``tests/integration/conf`` as ``_target_: standins.<name>``; tests put
this folder on ``sys.path`` (and on ``PYTHONPATH`` for subprocesses and sweep workers).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from eeslam.geometry import world_to_cell
from eeslam.policy import Decision, PolicyInput
from eeslam.types import FREE, OCCUPIED, UNKNOWN, GridSpec, OccupancyGrid, Pose2D, Scan
from eeslam.world.base import World
from eeslam.world.coverage import completeness, explorable_mask

SIDE = 40  # cells, 0.05 m each: a 2 m x 2 m room


def tiny_world(side_cells: int = SIDE, area_m2: float = 4.0) -> World:
    """A square room with one-cell walls, the start in the middle."""
    spec = GridSpec(0.05, 0.0, 0.0, side_cells, side_cells)
    occ = np.zeros(spec.shape, dtype=bool)
    occ[0, :] = occ[-1, :] = occ[:, 0] = occ[:, -1] = True
    half = 0.5 * side_cells * 0.05
    return World("tiny", spec, occ, Pose2D(half, half, 0.0), area_m2, source="test:tiny")


@dataclass(frozen=True)
class StandinObs:
    """Observation settings (unused)."""

    crop_cells: int = 8


class DiscSlam:
    """A perfect 'SLAM': reveals the ground truth within ``radius_m`` of the true pose."""

    name = "disc"

    def __init__(self, radius_m: float = 0.6) -> None:
        self.radius_m = radius_m
        self.world: World | None = None

    def bind(self, world: World) -> None:
        self.world = world

    def reset(self, spec: GridSpec, initial_pose: Pose2D, rng: np.random.Generator) -> None:
        self._spec = spec
        self._data = np.full(spec.shape, UNKNOWN, dtype=np.int8)
        self._pose = initial_pose
        self._traj: list[list[float]] = []

    def update_true(self, t_s: float, pose: Pose2D) -> None:
        assert self.world is not None
        self._pose = pose
        self._traj.append([t_s, pose.x_m, pose.y_m, pose.yaw_rad])
        ny, nx = self._spec.shape
        rows, cols = np.mgrid[0:ny, 0:nx]
        r0, c0 = world_to_cell(self._spec, np.array([pose.x_m]), np.array([pose.y_m]))
        near = (rows - r0[0]) ** 2 + (cols - c0[0]) ** 2 <= (self.radius_m / 0.05) ** 2
        self._data[near] = np.where(self.world.occupied[near], OCCUPIED, FREE)

    def update(self, inp: Any) -> None:  # the SlamBackend protocol; the env calls update_true
        return None

    @property
    def pose(self) -> Pose2D:
        return self._pose

    @property
    def covariance(self) -> np.ndarray:
        return np.eye(3) * 1e-4

    def occupancy(self) -> OccupancyGrid:
        return OccupancyGrid(self._data.copy(), self._spec)

    def trajectory(self) -> np.ndarray:
        return np.asarray(self._traj, dtype=np.float64).reshape(-1, 4)


class StandinEnv:
    """Unicycle kinematics in the tiny room; the constructor of ``ActiveSlamEnv``."""

    def __init__(self, world: World, sim_cfg: Any, slam: DiscSlam, reward: Any, obs_cfg: Any,
                 max_episode_steps: int = 2000, map_done_threshold: float | None = None) -> None:
        self.world, self.sim_cfg, self.slam, self.reward = world, sim_cfg, slam, reward
        self.max_episode_steps = max_episode_steps
        self.map_done_threshold = map_done_threshold
        self.mask = explorable_mask(world)
        slam.bind(world)

    def reset(self, seed: int | None = None) -> tuple[dict, dict]:
        self.rng = np.random.default_rng(seed)
        self.t_s, self.k, self.pose = 0.0, 0, self.world.start
        self.prev_action = np.zeros(2, dtype=np.float32)
        self.slam.reset(self.world.spec, self.pose, self.rng)
        self.slam.update_true(0.0, self.pose)
        return {}, {}

    def _scan(self) -> Scan:
        return Scan(np.full(8, np.inf), 0.0, np.pi / 4, 0.12, 3.5, self.t_s)

    def policy_input(self) -> PolicyInput:
        m = self.slam.occupancy()
        return PolicyInput({}, self._scan(), m, self.slam.pose, self.slam.covariance, self.t_s,
                           completeness(m, self.mask), self.prev_action, self.sim_cfg.dt_s,
                           self.sim_cfg.v_max_m_s, self.sim_cfg.w_max_rad_s)

    def step(self, action: np.ndarray) -> tuple[dict, float, bool, bool, dict]:
        dt = self.sim_cfg.dt_s
        v = float(np.clip(action[0], 0, 1)) * self.sim_cfg.v_max_m_s
        w = float(np.clip(action[1], -1, 1)) * self.sim_cfg.w_max_rad_s
        p = self.pose
        self.pose = Pose2D(p.x_m + v * dt * np.cos(p.yaw_rad), p.y_m + v * dt * np.sin(p.yaw_rad),
                           p.yaw_rad + w * dt)
        self.t_s += dt
        self.k += 1
        self.prev_action = np.asarray(action, dtype=np.float32)
        self.slam.update_true(self.t_s, self.pose)
        comp = completeness(self.slam.occupancy(), self.mask)
        r, c = world_to_cell(self.world.spec, np.array([self.pose.x_m]), np.array([self.pose.y_m]))
        collided = bool(self.world.occupied[r[0], c[0]])
        done = self.map_done_threshold is not None and comp >= self.map_done_threshold
        truncated = self.k >= self.max_episode_steps
        info: dict[str, Any] = {"t_s": self.t_s, "pose_true": self.pose,
                                "pose_est": self.slam.pose, "collided": collided,
                                "completeness": comp, "reward_terms": {}}
        if collided or done:
            info["termination"] = "collision" if collided else "map_done"
        return {}, comp, collided or done, truncated, info


class CirclePolicy:
    """Drives a circle; phase ``explore`` for ``explore_steps`` steps, then ``exploit``; stops
    after ``stop_after`` steps; sleeps ``sleep_s`` per step (to make a run last)."""

    name = "circle"

    def __init__(self, v: float = 0.6, w: float = 0.25, explore_steps: int = 10_000,
                 stop_after: int = 10_000, sleep_s: float = 0.0) -> None:
        self.v, self.w = v, w
        self.explore_steps, self.stop_after, self.sleep_s = explore_steps, stop_after, sleep_s

    def reset(self, world: World, rng: np.random.Generator) -> None:
        self.k = 0

    def act(self, inp: PolicyInput) -> Decision:
        if self.sleep_s:
            time.sleep(self.sleep_s)
        self.k += 1
        if self.k > self.stop_after:
            return Decision(np.zeros(2), stop_reason="route_done")
        phase = "explore" if self.k <= self.explore_steps else "exploit"
        return Decision(np.array([self.v, self.w]), phase=phase)


class BrokenPolicy(CirclePolicy):
    """Fails on bad input at reset, as a policy with an unfit checkpoint does."""

    def reset(self, world: World, rng: np.random.Generator) -> None:
        from eeslam.errors import EeslamInputError

        raise EeslamInputError("ckpt.pt", "actor.weight", "shape (2, 64) does not fit (2, 32)")


class NanPolicy(CirclePolicy):
    """Drives with NaN, as a policy whose checkpoint holds NaN weights does."""

    def act(self, inp: PolicyInput) -> Decision:
        return Decision(np.array([np.nan, 0.0]), phase="explore")
