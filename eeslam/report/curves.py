"""Completeness against time and against path length, per method and environment, with 95 %
t-bands over seeds — read from the run folders' ``steps.csv`` (pure computation, no plotting).

Each run's trace is held at its last value after the run ended (its map does not change any
more), so that runs of different lengths average on one axis; the band at a point is the
95 % t interval of the seeds' mean there (:func:`scipy.stats.t`), absent for a single seed.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy import stats

from eeslam.errors import EeslamInputError

#: The x axes a curve can be drawn against: steps.csv-derived column -> axis label.
AXES = {"t_s": "time (s)", "path_m": "path length (m)"}
#: Points of the common x grid of a band.
GRID_POINTS = 200


@dataclass(frozen=True)
class RunTrace:
    """One run's completeness trace: ``t_s``, ``path_m`` (ground-truth path length so far) and
    ``completeness`` in [0, 1], all ``(n,)`` float64, starting at the first recorded step."""

    t_s: np.ndarray
    path_m: np.ndarray
    completeness: np.ndarray


@dataclass(frozen=True)
class Band:
    """Mean completeness over ``n_runs`` runs on ``x`` and its 95 % band ``lo``..``hi``
    (equal to the mean where fewer than two runs or no spread)."""

    x: np.ndarray
    mean: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    n_runs: int


def read_trace(steps_csv: Path) -> RunTrace:
    """The trace of one ``steps.csv`` (:func:`eeslam.recording.steps_csv`)."""
    import pandas as pd

    try:
        df = pd.read_csv(steps_csv)
    except (OSError, ValueError) as exc:
        raise EeslamInputError(steps_csv, "steps.csv", f"unreadable ({exc})") from None
    for col in ("t_s", "x_true_m", "y_true_m", "completeness"):
        if col not in df:
            raise EeslamInputError(steps_csv, col, "column missing")
    xy = df[["x_true_m", "y_true_m"]].to_numpy(dtype=np.float64)
    step = np.hypot(*np.diff(xy, axis=0).T) if len(xy) > 1 else np.zeros(0)
    return RunTrace(df["t_s"].to_numpy(dtype=np.float64),
                    np.concatenate([[0.0], np.cumsum(step)]),
                    df["completeness"].to_numpy(dtype=np.float64))


def band(traces: Sequence[RunTrace], axis: str = "t_s", confidence: float = 0.95) -> Band:
    """Mean and t-band of ``traces`` against ``axis`` (a key of :data:`AXES`)."""
    if axis not in AXES:
        raise EeslamInputError(None, "axis", f"must be one of {', '.join(AXES)}")
    traces = [t for t in traces if len(t.t_s)]
    if not traces:
        raise EeslamInputError(None, "traces", "no run with recorded steps")
    xs = [getattr(t, axis) for t in traces]
    x = np.linspace(0.0, max(float(v[-1]) for v in xs), GRID_POINTS)
    ys = np.stack([np.interp(x, v, t.completeness, left=t.completeness[0],
                             right=t.completeness[-1]) for v, t in zip(xs, traces)])
    mean = ys.mean(axis=0)
    n = ys.shape[0]
    if n < 2:
        return Band(x, mean, mean.copy(), mean.copy(), n)
    sem = stats.sem(ys, axis=0)
    half = np.where(sem > 0, stats.t.ppf(0.5 + confidence / 2, n - 1) * sem, 0.0)
    return Band(x, mean, np.clip(mean - half, 0.0, 1.0), np.clip(mean + half, 0.0, 1.0), n)
