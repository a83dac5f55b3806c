"""The TurtleBot3 Burger simulator: kinematics, drifting wheel odometry, LDS-01 scan, collisions.

One control period of :meth:`Simulator.step`:

1. clip and scale the normalised action (``v in [0, 1]``, ``omega in [-1, 1]``) to
   ``(v, omega)`` and integrate the true pose exactly over ``dt_s`` (:mod:`eeslam.sim.motion`);
2. advance the odometry pose by a noisy copy of the true motion (odometry motion model);
3. cast the scan at the new true pose (:mod:`eeslam.sim.lidar`), add range noise;
4. check collision: ``"footprint"`` — an occupied cell lies within ``robot_radius_m`` of the true
   position (exact point-to-cell-square distance); ``"min_range"`` — the paper's rule (§4.1.2):
   the nearest obstacle along any beam, noise-free, is closer than ``collision_min_range_m``.

:class:`BatchSimulator` steps many robots with one batched ray cast; its results are identical
to stepping each :class:`Simulator` on its own (:func:`step_batch` casts each robot in its own
world).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numba import njit

from eeslam.errors import EeslamInputError
from eeslam.sim.lidar import CastGrid, beam_angles, build_cast_grid, cast_rays, measure_ranges
from eeslam.sim.motion import (
    integrate_unicycle,
    relative_pose,
    sample_odometry_motion,
    scale_action,
)
from eeslam.types import Pose2D, Scan
from eeslam.world.base import World


@dataclass(frozen=True)
class SimConfig:
    """Robot and sensor parameters (defaults: TurtleBot3 Burger with an LDS-01).

    Odometry alphas follow :func:`eeslam.sim.motion.sample_odometry_motion` (variances:
    ``alpha1`` rad²/rad², ``alpha2`` rad²/m², ``alpha3`` m²/m², ``alpha4`` m²/rad²).
    """

    v_max_m_s: float = 0.22
    w_max_rad_s: float = 2.84
    dt_s: float = 0.2
    robot_radius_m: float = 0.105
    n_beams: int = 360
    range_min_m: float = 0.12
    range_max_m: float = 3.5
    range_noise_std_m: float = 0.01
    odom_alpha1: float = 0.005
    odom_alpha2: float = 0.0005
    odom_alpha3: float = 0.002
    odom_alpha4: float = 0.0005
    collision_rule: Literal["footprint", "min_range"] = "footprint"
    collision_min_range_m: float = 0.12

    def __post_init__(self) -> None:
        positive = ("v_max_m_s", "w_max_rad_s", "dt_s", "robot_radius_m", "range_max_m")
        for name in positive:
            if not float(getattr(self, name)) > 0.0:
                raise EeslamInputError(None, f"sim.{name}", "must be > 0")
        nonneg = ("range_min_m", "range_noise_std_m", "collision_min_range_m",
                  "odom_alpha1", "odom_alpha2", "odom_alpha3", "odom_alpha4")
        for name in nonneg:
            if not float(getattr(self, name)) >= 0.0:
                raise EeslamInputError(None, f"sim.{name}", "must be >= 0")
        if int(self.n_beams) < 1:
            raise EeslamInputError(None, "sim.n_beams", "must be >= 1")
        if self.range_min_m >= self.range_max_m:
            raise EeslamInputError(None, "sim.range_min_m", "must be < range_max_m")
        if self.collision_rule not in ("footprint", "min_range"):
            raise EeslamInputError(
                None, "sim.collision_rule", f"must be 'footprint' or 'min_range', got "
                f"{self.collision_rule!r}")

    @property
    def odom_alphas(self) -> tuple[float, float, float, float]:
        return (self.odom_alpha1, self.odom_alpha2, self.odom_alpha3, self.odom_alpha4)


@dataclass(frozen=True)
class SimStep:
    """State after a reset or a control period.

    ``odom_delta`` is ``⊖odom_{t-1} ⊕ odom_t`` (frame of the previous odometry pose; zero at
    reset); ``scan`` the measured scan at ``pose_true`` (``+inf`` = no return).
    """

    t_s: float
    pose_true: Pose2D
    pose_odom: Pose2D
    odom_delta: Pose2D
    scan: Scan
    collided: bool


@njit(cache=True)
def _footprint_hits(occ, box_dist, gx, gy, radius_cells):  # type: ignore[no-untyped-def]
    """Whether an occupied (closed) cell lies closer than ``radius_cells`` to ``(gx, gy)``."""
    ny, nx = occ.shape
    ix = int(math.floor(gx))
    iy = int(math.floor(gy))
    if 0 <= ix < nx and 0 <= iy < ny and box_dist[iy, ix] >= radius_cells:
        return False
    k = int(math.ceil(radius_cells)) + 1
    r2 = radius_cells * radius_cells
    for j in range(iy - k, iy + k + 1):
        for i in range(ix - k, ix + k + 1):
            if j < 0 or i < 0 or j >= ny or i >= nx or not occ[j, i]:
                continue
            ex = max(i - gx, 0.0, gx - (i + 1.0))
            ey = max(j - gy, 0.0, gy - (j + 1.0))
            if ex * ex + ey * ey < r2:
                return True
    return False


def footprint_collides(grid: CastGrid, x_m: float, y_m: float, radius_m: float) -> bool:
    """Whether a disc of ``radius_m`` at ``(x_m, y_m)`` (world frame) overlaps an occupied cell."""
    s = grid.spec
    return bool(_footprint_hits(
        grid.occupied, grid.edt_cells, (x_m - s.origin_x_m) / s.resolution_m,
        (y_m - s.origin_y_m) / s.resolution_m, radius_m / s.resolution_m))


class Simulator:
    """One simulated robot in a :class:`~eeslam.world.base.World`.

    Parameters
    ----------
    world
        Ground truth (only ``occupied`` and ``spec`` are used).
    cfg
        Robot and sensor parameters.
    cast_grid
        Precomputed :func:`~eeslam.sim.lidar.build_cast_grid` of the world (shared by a batch).
    """

    def __init__(self, world: World, cfg: SimConfig, cast_grid: CastGrid | None = None) -> None:
        self.world = world
        self.cfg = cfg
        self.grid = (cast_grid if cast_grid is not None
                     else build_cast_grid(world.occupied, world.spec))
        self.angles_rad = beam_angles(cfg.n_beams)
        self._rng = np.random.default_rng(0)
        self._pose_true = np.zeros(3)
        self._pose_odom = np.zeros(3)
        self._pose_odom_prev = np.zeros(3)
        self._t_s = 0.0

    @property
    def pose_true(self) -> np.ndarray:
        """Current true pose ``(3,)`` (a copy)."""
        return self._pose_true.copy()

    def reset(self, pose: Pose2D, rng: np.random.Generator) -> SimStep:
        """Put the robot at ``pose`` (world frame); odometry starts there with zero drift."""
        self._rng = rng
        self._pose_true = pose.as_array()
        self._pose_odom = self._pose_true.copy()
        self._pose_odom_prev = self._pose_true.copy()
        self._t_s = 0.0
        return self.finish(cast_rays(self.grid, self._pose_true, self.angles_rad,
                                     self.cfg.range_max_m)[0])

    def step(self, action: np.ndarray) -> SimStep:
        """Execute one control period of the normalised ``action`` ``(2,)``."""
        pose = self.advance(action)
        return self.finish(cast_rays(self.grid, pose, self.angles_rad, self.cfg.range_max_m)[0])

    def advance(self, action: np.ndarray) -> np.ndarray:
        """Move the true and odometry poses by one period; returns the new true pose ``(3,)``."""
        cfg = self.cfg
        v, w = scale_action(action, cfg.v_max_m_s, cfg.w_max_rad_s)
        prev = self._pose_true
        self._pose_true = integrate_unicycle(prev, v, w, cfg.dt_s)
        self._pose_odom_prev = self._pose_odom
        self._pose_odom = sample_odometry_motion(
            self._pose_odom, prev, self._pose_true, cfg.odom_alphas, self._rng)
        self._t_s += cfg.dt_s
        return self._pose_true

    def finish(self, raw_m: np.ndarray) -> SimStep:
        """Build the :class:`SimStep` from the noise-free ranges ``(n_beams,)`` at the true pose."""
        cfg = self.cfg
        ranges = measure_ranges(raw_m, cfg.range_min_m, cfg.range_max_m,
                                cfg.range_noise_std_m, self._rng)
        if cfg.collision_rule == "footprint":
            collided = footprint_collides(self.grid, self._pose_true[0], self._pose_true[1],
                                          cfg.robot_radius_m)
        else:
            collided = bool(raw_m.min() < cfg.collision_min_range_m)
        scan = Scan(ranges_m=ranges, angle_min_rad=0.0,
                    angle_increment_rad=2.0 * math.pi / cfg.n_beams, range_min_m=cfg.range_min_m,
                    range_max_m=cfg.range_max_m, stamp_s=self._t_s,
                    too_close=np.asarray(raw_m < cfg.range_min_m))
        return SimStep(
            t_s=self._t_s,
            pose_true=Pose2D.from_array(self._pose_true),
            pose_odom=Pose2D.from_array(self._pose_odom),
            odom_delta=Pose2D.from_array(relative_pose(self._pose_odom_prev, self._pose_odom)),
            scan=scan,
            collided=collided,
        )


def step_batch(sims: Sequence[Simulator], actions: np.ndarray) -> list[SimStep]:
    """Step several simulators with one batched ray cast per world.

    ``actions`` is ``(N, 2)``; results equal ``[s.step(a) for s, a in zip(sims, actions)]``.
    The simulators may be in different worlds (training envs that draw a new plan every
    episode): the robots that share a cast grid are cast together, each in its own world.
    """
    if len(sims) == 0:
        return []
    poses = np.stack([s.advance(a) for s, a in zip(sims, np.asarray(actions), strict=True)])
    groups: dict[tuple[int, SimConfig], list[int]] = {}     # the beams follow from the config
    for i, s in enumerate(sims):
        groups.setdefault((id(s.grid), s.cfg), []).append(i)
    raw: dict[int, np.ndarray] = {}
    for idx in groups.values():
        first = sims[idx[0]]
        raw.update(zip(idx, cast_rays(first.grid, poses[idx], first.angles_rad,
                                      first.cfg.range_max_m), strict=True))
    return [s.finish(raw[i]) for i, s in enumerate(sims)]


class BatchSimulator:
    """``num`` robots in one world, stepped together with a batched ray cast."""

    def __init__(self, world: World, cfg: SimConfig, num: int) -> None:
        grid = build_cast_grid(world.occupied, world.spec)
        self.sims = [Simulator(world, cfg, cast_grid=grid) for _ in range(int(num))]

    def __len__(self) -> int:
        return len(self.sims)

    def reset(self, index: int, pose: Pose2D, rng: np.random.Generator) -> SimStep:
        """Reset robot ``index``."""
        return self.sims[index].reset(pose, rng)

    def step(self, actions: np.ndarray) -> list[SimStep]:
        """Step every robot with ``actions`` ``(num, 2)``."""
        return step_batch(self.sims, actions)
