"""From a :class:`~eeslam.types.Scan` to robot-frame point sets (pure functions)."""

from __future__ import annotations

import numpy as np

from eeslam.types import Scan


def scan_to_points(scan: Scan, max_range_m: float, missing_ray_m: float
                   ) -> tuple[np.ndarray, np.ndarray]:
    """Split a scan into hit points and free-space ray ends, both ``(n, 2)`` robot frame (m).

    A beam is a hit when ``range_min_m <= r <= min(range_max_m, max_range_m)``; beams with no
    return (``inf``) or beyond ``max_range_m`` clear space up to ``missing_ray_m`` (Cartographer's
    ``missing_data_ray_length``). The laser is assumed at the robot origin.
    """
    r = scan.ranges_m
    a = scan.angles_rad
    rmax = min(scan.range_max_m, max_range_m)
    hit = np.isfinite(r) & (r >= scan.range_min_m) & (r <= rmax)
    miss = ~hit & ~(np.isfinite(r) & (r < scan.range_min_m))
    rh = r[hit]
    hits = np.stack([rh * np.cos(a[hit]), rh * np.sin(a[hit])], axis=1)
    rm = min(missing_ray_m, rmax)
    misses = np.stack([rm * np.cos(a[miss]), rm * np.sin(a[miss])], axis=1)
    return hits, misses


def voxel_filter(points_xy: np.ndarray, voxel_m: float) -> np.ndarray:
    """Keep the first point of every ``voxel_m`` square cell (order preserved), ``(m, 2)``."""
    if points_xy.shape[0] == 0 or voxel_m <= 0.0:
        return points_xy
    cells = np.floor(points_xy / voxel_m).astype(np.int64)
    keys = (cells[:, 0] << 32) + cells[:, 1]  # one int64 per cell (|index| < 2^31)
    _, first = np.unique(keys, return_index=True)
    return points_xy[np.sort(first)]


def transform_points(pose: np.ndarray, points_xy: np.ndarray) -> np.ndarray:
    """Apply SE(2) ``pose`` (3,) to points ``(n, 2)``."""
    c, s = np.cos(pose[2]), np.sin(pose[2])
    x = pose[0] + c * points_xy[:, 0] - s * points_xy[:, 1]
    y = pose[1] + s * points_xy[:, 0] + c * points_xy[:, 1]
    return np.stack([x, y], axis=1)
