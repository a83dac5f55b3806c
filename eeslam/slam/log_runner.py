"""Run a SLAM backend over a recorded laser log and score it (relations metric, evo APE).

Pure orchestration between :mod:`eeslam.datasets` (readers) and a :class:`SlamBackend`; the CLI
``eeslam-slam-bench`` and :mod:`eeslam.bench.slam` call these functions.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from eeslam.atomic import atomic_write_bytes
from eeslam.datasets.carmen import LaserLog
from eeslam.datasets.relations import Relations, relation_errors
from eeslam.errors import EeslamInputError
from eeslam.geometry import se2_between
from eeslam.slam.base import SlamBackend, SlamInput
from eeslam.slam.calibration import to_laser_frame
from eeslam.types import GridSpec, OccupancyGrid, Pose2D


@dataclass(frozen=True)
class LogRun:
    """A backend's trajectory over a log: ``trajectory`` (T, 4) ``[t_s, x, y, yaw]``."""

    trajectory: np.ndarray
    wall_s: float
    scans: int
    log_duration_s: float
    cpu_s: float = float("nan")  #: process CPU time of the updates (s)
    every: int = 1  #: every ``every``-th laser record was fed


def spec_for_log(log: LaserLog, resolution_m: float, margin_m: float) -> GridSpec:
    """A map grid covering the odometry path (in the frame of the first pose) plus ``margin_m``."""
    od = log.odom_array()
    rel = se2_between(od[0], od)
    lo = rel[:, :2].min(axis=0) - margin_m
    hi = rel[:, :2].max(axis=0) + margin_m
    n = np.ceil((hi - lo) / resolution_m).astype(int)
    return GridSpec(resolution_m, float(lo[0]), float(lo[1]), int(n[0]), int(n[1]))


def subsample(log: LaserLog, every: int, max_scans: int | None = None) -> list[Any]:
    """The first ``max_scans`` records (all if ``None``), then every ``every``-th of them
    (from the first): a sparser log with the same odometry (increments span the skipped
    records)."""
    if every < 1:
        raise EeslamInputError(None, "--every", f"must be >= 1, got {every}")
    recs = log.records[: max_scans] if max_scans else log.records
    return list(recs[::every])


def run_on_log(backend: SlamBackend, log: LaserLog, spec: GridSpec, seed: int = 0,
               max_scans: int | None = None, every: int = 1,
               laser_pose: np.ndarray | None = None) -> LogRun:
    """Feed every ``every``-th laser record (odometry increment since the last fed record +
    scan) to ``backend``; time the updates (wall and process CPU). With ``laser_pose``
    (``[x_m, y_m, yaw_rad]`` of the laser in the odometry frame) the increments are the laser's
    (:func:`~eeslam.slam.calibration.to_laser_frame`), so the trajectory is the laser's."""
    recs = subsample(log, every, max_scans)
    od = np.array([r.odom_pose.as_array() for r in recs])
    backend.reset(spec, Pose2D(0.0, 0.0, 0.0), np.random.default_rng(seed))
    deltas = se2_between(np.vstack([od[:1], od[:-1]]), od)
    if laser_pose is not None:
        deltas = to_laser_frame(deltas, laser_pose)
    t0 = time.perf_counter()
    c0 = time.process_time()
    for rec, d in zip(recs, deltas):
        backend.update(SlamInput(Pose2D.from_array(d), rec.scan, rec.t_s))
    fin = getattr(backend, "finalize", None)
    if callable(fin):
        fin()
    wall = time.perf_counter() - t0
    cpu = time.process_time() - c0
    dur = recs[-1].t_s - recs[0].t_s if recs else 0.0
    return LogRun(backend.trajectory(), wall, len(recs), float(dur), cpu, every)


def score_relations(run: LogRun, rel: Relations, rel_path: str, tolerance_s: float,
                    time_offset_s: float = 0.0) -> dict[str, Any]:
    """Relations metric summary; no matching relation is an input error (clock mismatch)."""
    tr = run.trajectory
    errs = relation_errors(rel, tr[:, 0] + time_offset_s, tr[:, 1:], tolerance_s)
    if errs.relations_used == 0:
        raise EeslamInputError(
            rel_path, "timestamps",
            f"no relation has both scans in the log within {tolerance_s} s; the clocks differ "
            "(e.g. relative vs absolute timestamps) — use a log on the relations' clock or "
            "--time-offset-s")
    out: dict[str, Any] = dict(errs.summary())
    out["match_tolerance_s"] = tolerance_s
    out.update(run_summary(run))
    return out


def run_summary(run: LogRun) -> dict[str, Any]:
    """Scans fed, wall and CPU seconds and the rates (``scans_per_cpu_s`` is the one-core
    figure on a shared machine)."""
    return {
        "scans": run.scans,
        "every": run.every,
        "wall_s": run.wall_s,
        "cpu_s": run.cpu_s,
        "log_duration_s": run.log_duration_s,
        "scans_per_s": run.scans / run.wall_s if run.wall_s > 0 else float("nan"),
        "scans_per_cpu_s": run.scans / run.cpu_s if run.cpu_s > 0 else float("nan"),
    }


def ape_vs_reference(run: LogRun, ref_t_s: np.ndarray, ref_poses: np.ndarray,
                     max_diff_s: float = 0.01) -> dict[str, Any]:
    """APE (translation, m) of the estimate against a reference trajectory through evo.

    Alignment: SE(3) Umeyama without scale (``align(correct_scale=False)``) after nearest-time
    association within ``max_diff_s``; both trajectories are planar (z = 0).
    """
    from evo.core import metrics, sync
    from evo.core.trajectory import PoseTrajectory3D

    def traj(t: np.ndarray, p: np.ndarray) -> PoseTrajectory3D:
        q = np.column_stack([np.cos(p[:, 2] / 2), np.zeros(len(p)), np.zeros(len(p)),
                             np.sin(p[:, 2] / 2)])
        xyz = np.column_stack([p[:, 0], p[:, 1], np.zeros(len(p))])
        return PoseTrajectory3D(positions_xyz=xyz, orientations_quat_wxyz=q, timestamps=t)

    tr = run.trajectory
    ref, est = sync.associate_trajectories(traj(ref_t_s, ref_poses), traj(tr[:, 0], tr[:, 1:]),
                                           max_diff=max_diff_s)
    est.align(ref, correct_scale=False)
    ape = metrics.APE(metrics.PoseRelation.translation_part)
    ape.process_data((ref, est))
    st = ape.get_all_statistics()
    return {"ape_alignment": "se3_umeyama_no_scale", "ape_pairs": int(ref.num_poses),
            "ape_rmse_m": float(st["rmse"]), "ape_mean_m": float(st["mean"]),
            "ape_max_m": float(st["max"]), "ape_max_diff_s": max_diff_s}


def finite_or_none(d: dict[str, Any]) -> dict[str, Any]:
    """JSON-safe copy: NaN/inf floats become ``None``."""
    return {k: (None if isinstance(v, float) and not math.isfinite(v) else v)
            for k, v in d.items()}


def odometry_run(log: LaserLog, max_scans: int | None = None, every: int = 1,
                 laser_pose: np.ndarray | None = None) -> LogRun:
    """Raw odometry as a trajectory (in the frame of the first fed pose; the laser's with
    ``laser_pose``, as :func:`run_on_log`): the reference every backend must beat on the same
    log."""
    recs = subsample(log, every, max_scans)
    od = np.array([r.odom_pose.as_array() for r in recs])
    rel = se2_between(od[0], od)
    if laser_pose is not None:
        rel = to_laser_frame(rel, laser_pose)
    traj = np.column_stack([[r.t_s for r in recs], rel])
    dur = recs[-1].t_s - recs[0].t_s if recs else 0.0
    return LogRun(traj, 0.0, len(recs), float(dur), 0.0, every)


def write_map_png(grid: OccupancyGrid, path: str | Path) -> None:
    """The map as an 8-bit PNG in map_server's colours (free 254, occupied 0, unknown 205;
    row 0 at the top), written atomically."""
    import cv2

    from eeslam.world.ros_map import encode_pixels, grid_to_ros_image_rows

    data = np.asarray(grid.data)
    pix = encode_pixels(data, "trinary" if np.isin(data, (-1, 0, 100)).all() else "raw")
    ok, buf = cv2.imencode(".png", np.ascontiguousarray(grid_to_ros_image_rows(pix)))
    if not ok:
        raise OSError(f"{path}: PNG encoding failed")
    atomic_write_bytes(Path(path), buf.tobytes())

