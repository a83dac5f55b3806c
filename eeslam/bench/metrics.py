"""Metrics benchmark: map scoring with registration, and one run's full metrics.

``run()`` measures, on an Env-3-sized map (15 m × 9 m at 0.05 m, 300 × 180 cells, a synthetic
multi-room raster with noise so the search is not trivial):

* ``registration_ms``: :func:`~eeslam.metrics.map_quality.find_registration` (FFT shift scores,
  11 rotations × 21² shifts); ``reference_registration_ms``: the same search with the direct
  per-shift lookup (:func:`~eeslam.metrics.map_quality._shift_scores`);
  ``ratio_vs_reference`` = reference / measured (how many times faster);
* ``map_quality_report_ms``: every convention, registered and not;
* ``run_metrics_ms``: :func:`~eeslam.metrics.run_metrics.compute_run_metrics` on a 2000-step
  trajectory with phases and a reference map (evo APE/RPE included).

Results go to ``results/bench/metrics.json`` (written atomically) and are returned.
"""

from __future__ import annotations

import json
import logging
import os
import platform
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from eeslam.atomic import atomic_write_json
from eeslam.metrics import map_quality as mq
from eeslam.metrics.run_metrics import compute_run_metrics
from eeslam.types import FREE, OCCUPIED, UNKNOWN, GridSpec, OccupancyGrid, Pose2D
from eeslam.world.base import World

log = logging.getLogger(__name__)


#: how the benchmark's estimate is displaced from the reference (content moved by this)
TRUE_MOTION = mq.Registration(tx_m=0.10, ty_m=-0.05, yaw_rad=0.0)


def _env3_like(rng: np.random.Generator) -> tuple[World, OccupancyGrid, OccupancyGrid]:
    spec = GridSpec(0.05, 0.0, 0.0, nx=300, ny=180)
    occ = np.zeros(spec.shape, dtype=bool)
    occ[:2, :] = occ[-2:, :] = occ[:, :2] = occ[:, -2:] = True
    occ[:, 100:102] = occ[:, 200:202] = True
    occ[90:92, :] = True
    for c in (100, 200):  # doors
        occ[40:58, c:c + 2] = occ[120:138, c:c + 2] = False
    occ[90:92, 40:60] = occ[90:92, 240:260] = False
    world = World("bench_env3", spec, occ, Pose2D(1.0, 1.0, 0.0), area_m2=135.0)
    ref = OccupancyGrid(np.where(occ, OCCUPIED, FREE).astype(np.int8), spec)
    est = mq.resample_to(ref, spec, TRUE_MOTION)
    est = est.astype(np.int8)
    est[rng.random(spec.shape) < 0.05] = UNKNOWN
    return world, OccupancyGrid(est, spec), ref


def _ms(fn: Callable[[], Any], repeats: int) -> float:
    fn()
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return float(best * 1e3)


def _direct_registration(est: OccupancyGrid, ref: OccupancyGrid) -> None:
    """The search of :func:`find_registration` scored by the direct lookup (the reference)."""
    xs, ys = mq.cell_to_world(est.spec, *np.nonzero(est.data >= mq.OCC_MIN))
    dist = np.minimum(mq.ndimage.distance_transform_edt(~(ref.data >= mq.OCC_MIN)), 5.0)
    d = np.arange(-10, 11)
    dr, dc = (a.ravel() for a in np.meshgrid(d, d, indexing="ij"))
    for k in range(-5, 6):
        th = np.deg2rad(k)
        c, s = np.cos(th), np.sin(th)
        r0, c0 = mq.world_to_cell(ref.spec, c * xs - s * ys, s * xs + c * ys)
        mq._shift_scores(dist, r0, c0, dr, dc, 5.0)


def run(out_dir: str | Path = "results/bench", repeats: int = 3, seed: int = 0) -> dict:
    """Measure, write ``<out_dir>/metrics.json`` atomically, and return the figures."""
    rng = np.random.default_rng(seed)
    world, est, ref = _env3_like(rng)
    reg_ms = _ms(lambda: mq.find_registration(est, ref), repeats)
    ref_ms = _ms(lambda: _direct_registration(est, ref), 1)
    n = 2000
    t = np.arange(n) * 0.2
    xy = np.column_stack([1.0 + 13.0 * (0.5 - 0.5 * np.cos(t / 40)), 1.0 + 0.001 * t])
    traj = np.column_stack([t, xy, np.zeros(n)])
    est_traj = traj + np.column_stack([np.zeros(n), rng.normal(0, 0.02, (n, 2)), np.zeros(n)])
    phases = ["explore"] * 1500 + ["exploit"] * 500
    found = mq.find_registration(est, ref)
    result = {
        "registration_ms": reg_ms,
        "reference_registration_ms": ref_ms,
        "ratio_vs_reference": ref_ms / reg_ms,
        "registration_found": {"tx_m": found.tx_m, "ty_m": found.ty_m,
                               "yaw_deg": float(np.rad2deg(found.yaw_rad))},
        "registration_expected": {"tx_m": -TRUE_MOTION.tx_m, "ty_m": -TRUE_MOTION.ty_m,
                                  "yaw_deg": 0.0},
        "map_quality_report_ms": _ms(lambda: mq.map_quality_report(est, ref), repeats),
        "run_metrics_ms": _ms(lambda: compute_run_metrics(
            traj, est_traj, est, world, phases=phases,
            completeness_trace=np.linspace(0, 1, n)), repeats),
        "map": "300 x 180 cells (15 m x 9 m at 0.05 m), 11 rotations x 441 shifts",
        "machine": f"{platform.machine()} {os.cpu_count()} cpus",
    }
    atomic_write_json(Path(out_dir) / "metrics.json", result)
    log.info("metrics bench: registration %.1f ms (direct %.1f ms, x%.1f), run metrics %.1f ms",
             reg_ms, ref_ms, result["ratio_vs_reference"], result["run_metrics_ms"])
    return result


if __name__ == "__main__":
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    print(json.dumps(run(), indent=2))  # noqa: T201  (CLI output)
