"""Where the tele-operator believes the robot is: dead reckoning of the commands, corrected by
matching the scan against the *known* floor plan.

A human driving the robot by hand sees where it is in the building; the scripted operator gets the
same independence from the SLAM estimate (whose errors are what the reference maps measure) by
localising in the ground-truth map: the pose is predicted with the commanded ``(v, omega)``
(:func:`eeslam.sim.motion.integrate_unicycle`), then corrected by an exhaustive search over a
small window of pose offsets that minimises the truncated mean squared distance of the scan end
points to the nearest wall (a likelihood-field scan matcher, Thrun, Burgard & Fox 2005, §6.4)
plus a penalty on the offset from the prediction (Cartographer's real-time correlative matcher's
``translation_delta_cost_weight`` / ``rotation_delta_cost_weight``): along a corridor the
match is flat, and without the prior the belief slid by the whole window every step (0.4 m off
in a 9.5 m long room of a generated plan, and MC drove into a block; docs/ASSUMPTIONS.md).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from eeslam.geometry import in_bounds, wrap_angle
from eeslam.sim.motion import integrate_unicycle
from eeslam.types import GridSpec, Pose2D, Scan
from eeslam.world.base import World


@dataclass(frozen=True)
class LocaliserConfig:
    """Search window (half-widths) and matcher settings."""

    window_m: float = 0.04
    window_rad: float = 0.03
    n_steps: int = 5
    n_points: int = 90
    truncate_m: float = 0.3
    prior_cost_m2: float = 2.5e-5
    """added to the mean squared residual (m²) at an offset of a full window from the
    prediction, quadratic in between (translation and rotation alike); 0: no prior"""


def likelihood_field_m(world: World) -> np.ndarray:
    """Distance (m) from every cell centre to the nearest ground-truth obstacle, ``(ny, nx)``."""
    occ = world.occupied
    if not occ.any():
        return np.full(occ.shape, np.inf)
    edt = ndimage.distance_transform_edt(~occ)
    return np.asarray(edt, dtype=np.float64) * world.spec.resolution_m


def match_scan(
    field_m: np.ndarray, world: World, pose: np.ndarray, scan: Scan, cfg: LocaliserConfig
) -> np.ndarray:
    """Best pose ``(3,)`` near ``pose`` for ``scan`` in the likelihood field (vectorised search)."""
    r = np.asarray(scan.ranges_m)
    ok = np.isfinite(r) & (r >= scan.range_min_m) & (r <= scan.range_max_m)
    if ok.sum() < 10:
        return pose
    idx = np.flatnonzero(ok)
    idx = idx[np.linspace(0, idx.size - 1, min(cfg.n_points, idx.size)).astype(np.int64)]
    rng, ang = r[idx], scan.angles_rad[idx]
    lin = np.linspace(-1.0, 1.0, cfg.n_steps)
    dx, dy, dth = np.meshgrid(lin * cfg.window_m, lin * cfg.window_m, lin * cfg.window_rad,
                              indexing="ij")
    cand = pose[None, :] + np.stack([dx.ravel(), dy.ravel(), dth.ravel()], axis=1)
    th = cand[:, 2:3] + ang[None, :]
    px = cand[:, 0:1] + rng[None, :] * np.cos(th)
    py = cand[:, 1:2] + rng[None, :] * np.sin(th)
    d = _bilinear(field_m, world.spec, px, py)
    score = (np.minimum(d, cfg.truncate_m) ** 2).mean(axis=1)
    score += cfg.prior_cost_m2 * ((dx.ravel() ** 2 + dy.ravel() ** 2) / cfg.window_m**2
                                  + (dth.ravel() / cfg.window_rad) ** 2)
    best = np.array(cand[int(np.argmin(score))], dtype=np.float64)
    best[2] = float(wrap_angle(float(best[2])))
    return best


def _bilinear(field_m: np.ndarray, spec: GridSpec, x_m: np.ndarray, y_m: np.ndarray) -> np.ndarray:
    """Bilinear interpolation of a cell-centred field at world points (``inf`` outside)."""
    gx = (x_m - spec.origin_x_m) / spec.resolution_m - 0.5
    gy = (y_m - spec.origin_y_m) / spec.resolution_m - 0.5
    c0 = np.floor(gx).astype(np.int64)
    r0 = np.floor(gy).astype(np.int64)
    fx, fy = gx - c0, gy - r0
    inside = in_bounds(spec, r0, c0) & in_bounds(spec, r0 + 1, c0 + 1)
    r0 = np.where(inside, r0, 0)
    c0 = np.where(inside, c0, 0)
    f = field_m
    v = ((1 - fy) * ((1 - fx) * f[r0, c0] + fx * f[r0, c0 + 1])
         + fy * ((1 - fx) * f[r0 + 1, c0] + fx * f[r0 + 1, c0 + 1]))
    return np.where(inside, v, np.inf)


class KnownMapLocaliser:
    """Stateful shell: the operator's pose belief (world frame)."""

    def __init__(self, world: World, cfg: LocaliserConfig | None = None) -> None:
        self.world = world
        self.cfg = cfg if cfg is not None else LocaliserConfig()
        self.field_m = likelihood_field_m(world)
        self.pose = world.start.as_array()

    def update(self, v_m_s: float, w_rad_s: float, dt_s: float, scan: Scan) -> Pose2D:
        """Predict with the last command, correct with ``scan``; returns the new belief."""
        pred = integrate_unicycle(self.pose, v_m_s, w_rad_s, dt_s)
        self.pose = match_scan(self.field_m, self.world, pred, scan, self.cfg)
        return Pose2D.from_array(self.pose)
