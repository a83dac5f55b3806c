"""The one entry point the runner calls to make a run's ``metrics.json``.

:func:`compute_run_metrics` is pure: it copies what it reads and returns a JSON-serialisable
dict (finite floats, ints, strings, bools, ``None``). Map quality against a reference map
(Table 3) is not a run metric: it compares two runs, so it is the scoring stage's
(:mod:`eeslam.report.scoring`).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from eeslam.metrics.cost import (
    REPORTED_COST_FORMULAS,
    average_speed_m_s,
    cost_j_per_m2,
    duration_s,
    path_length_m,
)
from eeslam.metrics.map_quality import resample_to
from eeslam.metrics.progress import progress_metrics
from eeslam.metrics.trajectory import trajectory_error
from eeslam.metrics.tum import check_traj
from eeslam.types import OccupancyGrid
from eeslam.world.base import World
from eeslam.world.coverage import completeness, explorable_mask

PHASES = ("explore", "exploit")


def on_world_grid(grid: OccupancyGrid, world: World) -> OccupancyGrid:
    """``grid`` itself when it is on the world's GridSpec, else resampled onto it (a copy)."""
    if grid.spec == world.spec:
        return grid
    return OccupancyGrid(resample_to(grid, world.spec).astype(np.int8), world.spec)
METRICS_SCHEMA_VERSION = 3   # 3: the ``progress`` block


def _costs(length_m: float, time_s: float, comp: float | None, area_m2: float) -> dict:
    if comp is None:
        return {name: None for name in REPORTED_COST_FORMULAS}
    return {name: cost_j_per_m2(name, length_m, time_s, comp, area_m2)
            for name in REPORTED_COST_FORMULAS}


def _phase_block(
    traj: np.ndarray, start: int, stop: int, comp_end: float | None, area_m2: float,
    t_end_s: float | None,
) -> dict:
    """Phase-only and cumulative (from the run start) path/time/cost of rows ``[start, stop)``."""
    # the phase's path includes the step from the previous phase's last pose
    lo = max(start - 1, 0)
    seg_len = path_length_m(traj[lo:stop, 1:3])
    seg_t = duration_s(traj[lo:stop, 0], t_end_s)
    cum_len = path_length_m(traj[:stop, 1:3])
    cum_t = duration_s(traj[:stop, 0], t_end_s)
    return {
        "rows": int(stop - start),
        "path_length_m": seg_len,
        "time_s": seg_t,
        "cumulative_path_length_m": cum_len,
        "cumulative_time_s": cum_t,
        "completeness": comp_end,
        "cost_j_per_m2": _costs(seg_len, seg_t, comp_end, area_m2),
        "cumulative_cost_j_per_m2": _costs(cum_len, cum_t, comp_end, area_m2),
    }


def _phase_metrics(
    traj: np.ndarray,
    phases: Sequence[str] | np.ndarray,
    mask: np.ndarray,
    world: World,
    final_comp: float,
    area_m2: float,
    completeness_trace: np.ndarray | None,
    phase_maps: dict[str, OccupancyGrid] | None,
    t_end_s: float | None,
) -> dict:
    labels = np.asarray(phases, dtype=object)
    if labels.shape != (traj.shape[0],):
        raise ValueError(f"phases must have one label per trajectory row ({traj.shape[0]}), "
                         f"got shape {labels.shape}")
    bad = set(labels.tolist()) - set(PHASES)
    if bad:
        raise ValueError(f"unknown phase labels {sorted(bad)}; expected {PHASES}")
    out: dict[str, dict | None] = {}
    last_row = int(traj.shape[0]) - 1
    for name in PHASES:
        idx = np.flatnonzero(labels == name)
        if idx.size == 0:
            out[name] = None
            continue
        start, stop = int(idx[0]), int(idx[-1]) + 1
        comp: float | None
        if phase_maps is not None and name in phase_maps:
            comp = completeness(on_world_grid(phase_maps[name], world), mask)
        elif stop - 1 == last_row:
            comp = final_comp
        elif completeness_trace is not None:
            comp = float(np.asarray(completeness_trace, dtype=np.float64)[stop - 1])
        else:
            comp = None
        # only the phase that ends the run stops at t_end_s
        t_end = t_end_s if stop - 1 == last_row else None
        out[name] = _phase_block(traj, start, stop, comp, area_m2, t_end)
    return out


def compute_run_metrics(
    traj_true: np.ndarray,
    traj_est: np.ndarray,
    final_map: OccupancyGrid,
    world: World,
    collided: bool = False,
    termination: str = "",
    phases: Sequence[str] | np.ndarray | None = None,
    t_end_s: float | None = None,
    completeness_trace: np.ndarray | None = None,
    phase_maps: dict[str, OccupancyGrid] | None = None,
) -> dict:
    """All metrics of one run (one metrics.json).

    Parameters
    ----------
    traj_true, traj_est
        ``(T, 4)`` float ``[t_s, x_m, y_m, yaw_rad]``, world frame; ground truth and SLAM estimate.
    final_map
        The SLAM map at the end of the run (ROS -1/0/100), normally on the world's GridSpec
        (another GridSpec is resampled onto it for completeness).
    world
        Ground truth: ``area_m2`` for the cost and the explorable mask for completeness.
    collided, termination
        Copied into the output.
    phases
        One label per ``traj_true`` row, ``"explore"`` or ``"exploit"``, or ``None``.
    t_end_s
        Simulated time at which the run stopped (default: the last stamp).
    completeness_trace
        Optional per-row completeness (0–1), used for a phase that ends before the run ends.
    phase_maps
        Optional ``{"explore": map at the end of exploration, ...}`` (preferred over the trace).

    Returns
    -------
    dict
        ``path_length_m``, ``time_s``, ``avg_speed_m_s``, ``completeness`` (0–1),
        ``area_m2``, ``cost_j_per_m2`` ({formula: J/m²}), ``collided``, ``termination``,
        ``ape_rmse_m``, ``rpe_trans_rmse_m``, ``rpe_rot_rmse_deg``, ``phases``
        ({"explore": {...}, "exploit": {...}} or ``None``).
    """
    true = check_traj(traj_true, "traj_true")
    est = check_traj(traj_est, "traj_est")
    if true.shape[0] == 0:
        raise ValueError("traj_true is empty")
    mask = explorable_mask(world)
    comp = completeness(on_world_grid(final_map, world), mask)
    length = path_length_m(true[:, 1:3])
    time = duration_s(true[:, 0], t_end_s)
    out: dict = {
        "schema_version": METRICS_SCHEMA_VERSION,
        "path_length_m": length,
        "time_s": time,
        "avg_speed_m_s": average_speed_m_s(length, time),
        "completeness": comp,
        "area_m2": float(world.area_m2),
        "cost_j_per_m2": _costs(length, time, comp, float(world.area_m2)),
        "collided": bool(collided),
        "termination": str(termination),
    }
    out.update(_traj_scores(true, est))
    out["progress"] = None if completeness_trace is None else progress_metrics(
        true, np.asarray(completeness_trace, dtype=np.float64))
    out["phases"] = None if phases is None else _phase_metrics(
        true, phases, mask, world, comp, float(world.area_m2), completeness_trace, phase_maps,
        t_end_s,
    )
    return out


def _traj_scores(true: np.ndarray, est: np.ndarray) -> dict:
    if true.shape[0] < 2 or est.shape[0] < 2:
        return {"ape_rmse_m": None, "rpe_trans_rmse_m": None, "rpe_rot_rmse_deg": None}
    try:
        te = trajectory_error(true, est)
    except Exception as exc:  # evo raises its own types when nothing associates
        return {"ape_rmse_m": None, "rpe_trans_rmse_m": None, "rpe_rot_rmse_deg": None,
                "trajectory_error": f"not computed: {exc}"}
    return {
        "ape_rmse_m": te.ape_rmse_m,
        "ape_max_m": te.ape_max_m,
        "rpe_trans_rmse_m": te.rpe_trans_rmse_m,
        "rpe_rot_rmse_deg": te.rpe_rot_rmse_deg,
        "trajectory_error": {"n_associated": te.n_associated, "max_diff_s": te.max_diff_s,
                             "rpe_delta_frames": te.rpe_delta_frames,
                             "alignment": te.alignment},
    }
