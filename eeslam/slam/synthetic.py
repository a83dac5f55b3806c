"""Synthetic laser sequences (ray cast in the 15 × 9 m test plan) for SLAM tests and benchmarks."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from eeslam.geometry import se2_between, se2_compose
from eeslam.sim.lidar import build_cast_grid, cast_rays, measure_ranges
from eeslam.sim.testing import multi_room_world
from eeslam.types import Scan


def loop_path(step_m: float = 0.1, laps: float = 1.3) -> np.ndarray:
    """Poses ``(T, 3)`` around the rectangle loop through three rooms of the 15 × 9 m plan."""
    wps = np.array([[8.45, 6.0], [12.45, 6.0], [12.45, 2.45], [8.45, 2.45], [8.45, 6.0]])
    seg = []
    for a, b in zip(wps[:-1], wps[1:]):
        n = int(np.ceil(np.linalg.norm(b - a) / step_m))
        f = np.arange(n)[:, None] / n
        xy = a + f * (b - a)
        yaw = np.full(n, np.arctan2(b[1] - a[1], b[0] - a[0]))
        seg.append(np.column_stack([xy, yaw]))
    lap = np.vstack(seg)
    n_total = int(len(lap) * laps)
    return np.vstack([lap] * int(np.ceil(laps)))[:n_total]


def make_sequence(rng: np.random.Generator, yaw_bias_rad: float = 0.004, step_m: float = 0.1,
                  laps: float = 1.3, noise_std_m: float = 0.01):
    """``(world, true poses (T, 3), odometry deltas (T, 3), scans)``; odometry has a yaw bias."""
    world = multi_room_world(0.05)
    grid = build_cast_grid(world.occupied, world.spec)
    truth = loop_path(step_m, laps)
    n = 360
    angles = 2 * np.pi / n * np.arange(n)
    raw = cast_rays(grid, truth, angles, 3.5)
    ranges = measure_ranges(raw, 0.12, 3.5, noise_std_m, rng)
    scans = [Scan(r, 0.0, 2 * np.pi / n, 0.12, 3.5, float(i)) for i, r in enumerate(ranges)]
    deltas = se2_between(np.vstack([truth[:1], truth[:-1]]), truth)
    deltas[1:, 2] += yaw_bias_rad
    deltas[1:, :2] *= 1.02
    return world, truth, deltas, scans


def odometry_path(start: np.ndarray, deltas: np.ndarray) -> np.ndarray:
    out = [start]
    for d in deltas[1:]:
        out.append(se2_compose(out[-1], d))
    return np.array(out)


def write_carmen_log(path: Path, odom: np.ndarray, ranges: np.ndarray, t0_s: float = 100.0,
                     dt_s: float = 0.5) -> Path:
    """A CARMEN log of ``FLASER`` lines: scan ``i`` (180 ranges, 1° apart from −90°; no-return
    beams as ``81.83``, the Intel log's max reading) with odometry pose ``odom[i]`` at
    ``t0_s + i · dt_s``."""
    r = np.where(np.isfinite(ranges), ranges, 81.83)
    lines = []
    for i, (p, row) in enumerate(zip(odom, r)):
        t = t0_s + dt_s * i
        pose = f"{p[0]:.5f} {p[1]:.5f} {p[2]:.5f}"
        lines.append(f"FLASER {len(row)} {' '.join(f'{v:.3f}' for v in row)} {pose} {pose} "
                     f"{t:.6f} host {t:.6f}")
    path.write_text("\n".join(lines) + "\n")
    return path


def write_relations(path: Path, poses: np.ndarray, pairs: list[tuple[int, int]],
                    t0_s: float = 100.0, dt_s: float = 0.5) -> Path:
    """Kümmerle relations (``t1 t2 dx dy dz droll dpitch dyaw``) between ``poses[i]`` and
    ``poses[j]`` for each ``(i, j)`` of ``pairs``, on :func:`write_carmen_log`'s clock."""
    rows = []
    for i, j in pairs:
        d = se2_between(poses[i], poses[j])
        rows.append(f"{t0_s + dt_s * i:.6f} {t0_s + dt_s * j:.6f} {d[0]:.6f} {d[1]:.6f} "
                    f"0 0 0 {d[2]:.6f}")
    path.write_text("\n".join(rows) + "\n")
    return path
