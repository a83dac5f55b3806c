"""Progress (stall) metrics of one run: when it stopped gaining map, how much of it was idle.

A policy that maps what it sees and then parks or shuttles scores like an explorer on final
completeness alone; these figures show it (issue #17's diagnostics). Pure functions of the
ground-truth trajectory and the per-row completeness trace.
"""

from __future__ import annotations

import numpy as np

PROGRESS_THRESHOLDS = (0.90, 0.95, 0.99)


def time_to_completeness_s(t_s: np.ndarray, trace: np.ndarray, level: float) -> float | None:
    """First stamp at which ``trace`` reaches ``level`` (``None`` when it never does)."""
    hit = np.flatnonzero(trace >= level)
    return float(t_s[hit[0]]) if hit.size else None


def last_gain_index(trace: np.ndarray, min_gain: float) -> int:
    """Row of the last completeness gain: the last row at which completeness had grown by at
    least ``min_gain`` since the previous counted gain (slow creeps count once they add up;
    ``0`` when it never grew)."""
    last, level = 0, float(trace[0]) if trace.size else 0.0
    for i in range(1, trace.size):
        if trace[i] >= level + min_gain:
            last, level = i, float(trace[i])
    return last


def distinct_cells(xy_m: np.ndarray, cell_m: float) -> int:
    """Number of distinct ``cell_m`` squares the trajectory's positions fall in."""
    if xy_m.shape[0] == 0:
        return 0
    cells = np.floor(np.asarray(xy_m, dtype=np.float64) / cell_m).astype(np.int64)
    return int(np.unique(cells, axis=0).shape[0])


def progress_metrics(traj_true: np.ndarray, trace: np.ndarray, *, min_gain: float = 1e-3,
                     cell_m: float = 0.3) -> dict:
    """``metrics.json``'s ``progress`` block.

    Parameters
    ----------
    traj_true
        ``(T, 4)`` ``[t_s, x_m, y_m, yaw_rad]``.
    trace
        ``(T,)`` completeness (0–1) after each row.
    min_gain
        Completeness increase that counts as a gain (0.1 pp by default).
    cell_m
        Side of the squares counted by ``distinct_cells_visited``.

    Returns
    -------
    dict
        ``time_to_completeness_s`` ({"0.90": s or None, …}), ``last_gain_s`` (stamp of the last
        gain), ``idle_after_last_gain_s``, ``no_gain_step_share`` (share of steps after which
        completeness was not above every earlier value), ``distinct_cells_visited`` and the two
        parameters.
    """
    t = np.asarray(traj_true[:, 0], dtype=np.float64)
    c = np.asarray(trace, dtype=np.float64)
    if c.shape != t.shape:
        raise ValueError(f"completeness trace has {c.shape[0]} rows, trajectory {t.shape[0]}")
    out: dict = {"min_gain": min_gain, "cell_m": cell_m}
    out["time_to_completeness_s"] = {f"{lv:.2f}": time_to_completeness_s(t, c, lv)
                                     for lv in PROGRESS_THRESHOLDS}
    if t.size == 0:
        return {**out, "last_gain_s": None, "idle_after_last_gain_s": None,
                "no_gain_step_share": None, "distinct_cells_visited": 0}
    i = last_gain_index(c, min_gain)
    new_high = c[1:] > np.maximum.accumulate(c)[:-1]
    out["last_gain_s"] = float(t[i])
    out["idle_after_last_gain_s"] = float(t[-1] - t[i])
    out["no_gain_step_share"] = float(1.0 - new_high.mean()) if new_high.size else 0.0
    out["distinct_cells_visited"] = distinct_cells(traj_true[:, 1:3], cell_m)
    return out
