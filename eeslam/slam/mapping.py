"""Log-odds occupancy grid mapping (Thrun, Burgard & Fox, *Probabilistic Robotics*, Table 9.1).

A scan is inserted from a known sensor pose with the one map-update kernel of every SLAM grid
(:mod:`eeslam.slam.grid_update`): every beam is traced through the grid with an exact cell walk
(Amanatides-Woo); the cell holding the end point gets ``logit(p_hit)``, every cell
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
from functools import cached_property, lru_cache

import numpy as np
from numba import njit

from eeslam.slam.grid_update import log_odds_update, logit, scan_cells_nb
from eeslam.types import GridSpec, Pose2D, Scan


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


@njit(cache=True)
def _apply_cells(logodds2, ros2, mask2, cells, n_hit, l_hit, l_miss, lmin, lmax, locc,  # type: ignore[no-untyped-def]
                 lfree):
    """The one update rule on ``cells`` (hits first), keeping ``ros`` in step; returns the
    change in known cells inside the mask."""
    logodds = logodds2.ravel()
    ros = ros2.ravel()
    mask = mask2.ravel()
    l_hit = np.float32(l_hit)  # stay in float32 arithmetic on the float32 map
    l_miss = np.float32(l_miss)
    lmin = np.float32(lmin)
    lmax = np.float32(lmax)
    locc = np.float32(locc)
    lfree = np.float32(lfree)
    known = 0
    for j in range(cells.shape[0]):
        i = cells[j]
        new = log_odds_update(logodds[i], l_hit if j < n_hit else l_miss, lmin, lmax)
        logodds[i] = new
        v = 100 if new > locc else (0 if new < lfree else -1)
        if mask[i]:
            known += (1 if v != -1 else 0) - (1 if ros[i] != -1 else 0)
        ros[i] = v
    return known


@njit(cache=True)
def _insert_scan(logodds, ros, stamp, mask, scan_id, x0, y0, c, s, ranges, cos_a, sin_a,  # type: ignore[no-untyped-def]
                 no_return_m, ox, oy, res, l_hit, l_miss, lmin, lmax, locc, lfree):
    """Rays of one scan (finite beams: hits at their return; no-return beams: free space up to
    ``no_return_m``, none when <= 0) in fractional cells, then the one map-update kernel and
    :func:`_apply_cells`. The ray ends use the arithmetic of
    :func:`eeslam.slam.scan_points.transform_points` on sensor-frame points (beam direction
    cosines from NumPy), so that every backend's rays land in the same cells."""
    n = ranges.shape[0]
    ends = np.empty((n, 2))
    is_hit = np.empty(n, dtype=np.bool_)
    m = 0
    for i in range(n):
        r = ranges[i]
        hit = math.isfinite(r)
        if not hit:
            if no_return_m <= 0.0:
                continue
            r = no_return_m
        px = r * cos_a[i]
        py = r * sin_a[i]
        ends[m, 0] = ((y0 + s * px + c * py) - oy) / res
        ends[m, 1] = ((x0 + c * px - s * py) - ox) / res
        is_hit[m] = hit
        m += 1
    origin = np.array([(y0 - oy) / res, (x0 - ox) / res])
    cells, n_hit = scan_cells_nb(origin, ends[:m], is_hit[:m], stamp.shape[0], stamp.shape[1],
                                 stamp, scan_id)
    return _apply_cells(logodds, ros, mask, cells, n_hit, l_hit, l_miss, lmin, lmax, locc,
                        lfree)


@lru_cache(maxsize=8)
def beam_cos_sin(n_beams: int, angle_min_rad: float, angle_increment_rad: float
                 ) -> tuple[np.ndarray, np.ndarray]:
    """``(cos, sin)`` of :attr:`Scan.angles_rad` (read-only ``(n_beams,)`` float64), computed
    once per lidar layout: every scan of a sensor has the same beam directions."""
    a = Scan(np.zeros(n_beams), angle_min_rad, angle_increment_rad, 0.0, 1.0).angles_rad
    out = np.cos(a), np.sin(a)
    for arr in out:
        arr.flags.writeable = False
    return out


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
    no_return_m = (cfg.no_return_range_m if cfg.no_return_range_m is not None
                   else scan.range_max_m) if cfg.insert_no_return else 0.0
    if not stamp.flags.c_contiguous or stamp.dtype != np.int32:
        raise ValueError("insert_scan_inplace: stamp must be a C-contiguous int32 array")
    cos_a, sin_a = beam_cos_sin(int(scan.ranges_m.shape[0]), float(scan.angle_min_rad),
                                float(scan.angle_increment_rad))
    yaw = np.float64(pose.yaw_rad)  # NumPy's cos/sin, as transform_points
    return int(_insert_scan(
        logodds, ros, stamp, count_mask, np.int32(scan_id), float(pose.x_m), float(pose.y_m),
        float(np.cos(yaw)), float(np.sin(yaw)), np.asarray(scan.ranges_m, dtype=np.float64),
        cos_a, sin_a, float(no_return_m), spec.origin_x_m, spec.origin_y_m,
        spec.resolution_m, cfg.l_hit, cfg.l_miss, cfg.logodds_min, cfg.logodds_max,
        cfg.l_occupied, cfg.l_free))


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
