"""Log-odds occupancy grid mapping (Thrun, Burgard & Fox, *Probabilistic Robotics*, Table 9.1).

A scan is inserted from a known sensor pose: every beam is traced through the grid with an
exact cell walk (Amanatides-Woo); the cell holding the end point gets ``logit(p_hit)``, every cell
the beam crosses before it gets ``logit(p_miss)``; values are clamped to
``[logodds_min, logodds_max]``. As in Cartographer's ``ProbabilityGridRangeDataInserter2D``, a
cell is updated **at most once per scan** and hits win over misses (hits are inserted first).

No-return beams (``+inf``): with ``insert_no_return=True`` (the default) a no-return beam clears
free space up to ``no_return_range_m`` (``None``: the scan's ``range_max_m``), the rule of this
harness's graph and particle-filter backends (``missing_ray_length_m`` clipped to the scan's
range, ``eeslam.slam.scan_points``), so a policy sees the same kind of map on every backend.
``insert_no_return=False`` clears nothing along them, as ROS Cartographer does after dropping
LaserScan readings outside ``[range_min, range_max]`` (docs/ASSUMPTIONS.md, "Oracle mapping").

Conversion to ROS values uses map_server's thresholds: ``p > occupied_thresh`` → 100,
``p < free_thresh`` → 0, otherwise -1 (unknown).

The insertion kernel updates the caller's arrays in place (the map is the backend's state and a
copy per beam would dominate the cost); everything else is pure.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numba import njit

from eeslam.types import GridSpec, Pose2D, Scan


def logit(p: float) -> float:
    """``log(p / (1 - p))``."""
    return math.log(p / (1.0 - p))


@dataclass(frozen=True)
class LogOddsConfig:
    """Inverse sensor model and ROS conversion thresholds (probabilities in (0, 1))."""

    p_hit: float = 0.7
    p_miss: float = 0.4
    logodds_min: float = -4.0
    logodds_max: float = 4.0
    occupied_thresh: float = 0.65
    free_thresh: float = 0.196
    insert_no_return: bool = True
    no_return_range_m: float | None = None

    def __post_init__(self) -> None:
        for name in ("p_hit", "p_miss", "occupied_thresh", "free_thresh"):
            v = float(getattr(self, name))
            if not 0.0 < v < 1.0:
                raise ValueError(f"mapping.{name} must be in (0, 1), got {v}")
        if not self.p_miss < 0.5 < self.p_hit:
            raise ValueError("mapping: need p_miss < 0.5 < p_hit")
        if not self.free_thresh < self.occupied_thresh:
            raise ValueError("mapping: need free_thresh < occupied_thresh")

    @cached_property
    def l_hit(self) -> float:
        return logit(self.p_hit)

    @cached_property
    def l_miss(self) -> float:
        return logit(self.p_miss)

    @cached_property
    def l_occupied(self) -> float:
        return logit(self.occupied_thresh)

    @cached_property
    def l_free(self) -> float:
        return logit(self.free_thresh)

    def new_maps(self, spec: GridSpec) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Empty ``(logodds float32, ros int8, stamp int32)`` arrays of shape ``spec.shape``."""
        return (np.zeros(spec.shape, dtype=np.float32), np.full(spec.shape, -1, dtype=np.int8),
                np.zeros(spec.shape, dtype=np.int32))


@njit(cache=True, inline="always")
def _apply(logodds, ros, stamp, scan_id, mask, i, delta, lmin, lmax, locc, lfree):  # type: ignore[no-untyped-def]
    """Update flat cell ``i`` once per scan; return the change in known masked cells."""
    if stamp[i] == scan_id:
        return 0
    stamp[i] = scan_id
    new = min(max(logodds[i] + delta, lmin), lmax)
    logodds[i] = new
    old_known = ros[i] != -1
    v = 100 if new > locc else (0 if new < lfree else -1)
    ros[i] = v
    return mask[i] * ((v != -1) - old_known)


@njit(cache=True, inline="always")
def _exit_t(p, d, n):  # type: ignore[no-untyped-def]
    """Ray parameter where coordinate ``p + t d`` leaves ``[0, n)`` (inf if it never does)."""
    if d > 0.0:
        return (n - p) / d
    if d < 0.0:
        return -p / d
    return np.inf


@njit(cache=True)
def _insert_scan(logodds2, ros2, stamp2, scan_id, mask2, gx0, gy0, yaw, ranges_cells, angles,  # type: ignore[no-untyped-def]
                 no_return_cells, l_hit, l_miss, lmin, lmax, locc, lfree):
    ny, nx = logodds2.shape
    l_hit = np.float32(l_hit)  # stay in float32 arithmetic on the float32 map
    l_miss = np.float32(l_miss)
    lmin = np.float32(lmin)
    lmax = np.float32(lmax)
    locc = np.float32(locc)
    lfree = np.float32(lfree)
    logodds = logodds2.ravel()
    ros = ros2.ravel()
    stamp = stamp2.ravel()
    mask = mask2.ravel()
    n = ranges_cells.shape[0]
    cs = np.empty(n)
    sn = np.empty(n)
    known = 0
    for b in range(n):  # hits first: they win over misses of the same scan
        a = yaw + angles[b]
        cs[b] = math.cos(a)
        sn[b] = math.sin(a)
        r = ranges_cells[b]
        if not math.isfinite(r):
            continue
        hx = gx0 + r * cs[b]
        hy = gy0 + r * sn[b]
        if 0.0 <= hx < nx and 0.0 <= hy < ny:
            known += _apply(logodds, ros, stamp, scan_id, mask, int(hy) * nx + int(hx), l_hit,
                            lmin, lmax, locc, lfree)
    if not (0.0 <= gx0 < nx and 0.0 <= gy0 < ny):
        return known
    ix0 = int(gx0)
    iy0 = int(gy0)
    for b in range(n):
        length = ranges_cells[b]
        if not math.isfinite(length):
            if no_return_cells <= 0.0:
                continue
            length = no_return_cells
        dx = cs[b]
        dy = sn[b]
        # stay in the grid (margin: the walk's accumulated crossings must not step outside)
        length = min(length, _exit_t(gx0, dx, nx) - 1e-6, _exit_t(gy0, dy, ny) - 1e-6)
        sx = 1 if dx > 0.0 else -1
        sy = nx if dy > 0.0 else -nx
        tdx = abs(1.0 / dx) if dx != 0.0 else np.inf
        tdy = abs(1.0 / dy) if dy != 0.0 else np.inf
        tx = ((ix0 + 1.0 - gx0) / dx if dx > 0.0 else (ix0 - gx0) / dx) if dx != 0.0 else np.inf
        ty = ((iy0 + 1.0 - gy0) / dy if dy > 0.0 else (iy0 - gy0) / dy) if dy != 0.0 else np.inf
        i = iy0 * nx + ix0
        t = 0.0
        while t < length:
            if stamp[i] != scan_id:  # _apply, written out: this loop is the hot path
                stamp[i] = scan_id
                new = min(max(logodds[i] + l_miss, lmin), lmax)
                logodds[i] = new
                old_known = ros[i] != -1
                v = 100 if new > locc else (0 if new < lfree else -1)
                ros[i] = v
                if mask[i]:
                    known += (1 if v != -1 else 0) - (1 if old_known else 0)
            if tx < ty:
                t = tx
                tx += tdx
                i += sx
            else:
                t = ty
                ty += tdy
                i += sy
    return known


def insert_scan_inplace(
    logodds: np.ndarray,
    ros: np.ndarray,
    stamp: np.ndarray,
    scan_id: int,
    count_mask: np.ndarray,
    spec: GridSpec,
    pose: Pose2D,
    scan: Scan,
    cfg: LogOddsConfig,
) -> int:
    """Insert ``scan`` taken at sensor ``pose`` (map frame) into ``logodds`` in place.

    Parameters
    ----------
    logodds
        ``(ny, nx)`` float32 log-odds map (0 = unknown prior), updated in place.
    ros
        ``(ny, nx)`` int8 ROS values of ``logodds`` (-1/0/100, see :func:`logodds_to_ros`),
        kept in step with it in place.
    stamp
        ``(ny, nx)`` int32 scratch: id of the last scan that touched each cell, updated in place.
    scan_id
        A number different from every earlier scan's id (for example a counter from 1).
    count_mask
        ``(ny, nx)`` bool: cells whose change to/from "known" is counted.
    spec
        Geometry of the map.

    Returns
    -------
    int
        Change in the number of known (free or occupied) cells inside ``count_mask``.
    """
    res = spec.resolution_m
    ranges_cells = np.asarray(scan.ranges_m, dtype=np.float64) / res
    no_return_m = (cfg.no_return_range_m if cfg.no_return_range_m is not None
                   else scan.range_max_m) if cfg.insert_no_return else 0.0
    return int(_insert_scan(
        logodds, ros, stamp, int(scan_id), count_mask,
        (pose.x_m - spec.origin_x_m) / res, (pose.y_m - spec.origin_y_m) / res, pose.yaw_rad,
        ranges_cells, scan.angles_rad, no_return_m / res,
        cfg.l_hit, cfg.l_miss, cfg.logodds_min, cfg.logodds_max, cfg.l_occupied, cfg.l_free))


@njit(cache=True)
def _to_ros(logodds, locc, lfree):  # type: ignore[no-untyped-def]
    out = np.empty(logodds.shape, dtype=np.int8)
    flat_in = logodds.ravel()
    flat_out = out.ravel()
    for i in range(flat_in.shape[0]):
        v = flat_in[i]
        flat_out[i] = 100 if v > locc else (0 if v < lfree else -1)
    return out


def logodds_to_ros(logodds: np.ndarray, occupied_thresh: float, free_thresh: float) -> np.ndarray:
    """ROS occupancy values (int8 -1/0/100) of a log-odds map, map_server thresholds.

    >>> logodds_to_ros(np.array([[0.0, 2.0, -2.0]]), 0.65, 0.196).tolist()
    [[-1, 100, 0]]
    """
    arr = np.ascontiguousarray(logodds)
    kind = arr.dtype.type if arr.dtype == np.float32 else np.float64  # compare as the kernel does
    return _to_ros(arr, kind(logit(occupied_thresh)),  # type: ignore[no-any-return]
                   kind(logit(free_thresh)))
