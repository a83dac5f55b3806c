"""Progress (stall) metrics: a run that parks after mapping what it sees shows it."""

from __future__ import annotations

import numpy as np
import pytest

from eeslam.metrics.progress import distinct_cells, last_gain_index, progress_metrics


def _traj(xy: np.ndarray, dt: float = 0.2) -> np.ndarray:
    t = np.arange(xy.shape[0]) * dt
    return np.column_stack([t, xy, np.zeros(xy.shape[0])])


def test_a_parking_run_reports_its_last_gain_and_idle_time() -> None:
    n = 1000
    xy = np.zeros((n, 2))
    xy[:100, 0] = np.linspace(0.0, 2.0, 100)      # drives 2 m in 20 s, then parks
    xy[100:, 0] = 2.0
    trace = np.concatenate([np.linspace(0.2, 0.89, 100), np.full(n - 100, 0.89)])
    p = progress_metrics(_traj(xy), trace)
    assert p["last_gain_s"] == pytest.approx(99 * 0.2)
    assert p["idle_after_last_gain_s"] == pytest.approx((n - 1 - 99) * 0.2)
    assert p["no_gain_step_share"] == pytest.approx((n - 1 - 99) / (n - 1))
    assert p["time_to_completeness_s"] == {"0.90": None, "0.95": None, "0.99": None}
    assert p["distinct_cells_visited"] == 7          # x in [0, 2] m over 0.3 m squares


def test_slow_creeps_count_once_they_add_up_and_noise_does_not() -> None:
    trace = np.array([0.5, 0.5004, 0.5008, 0.5012, 0.5011, 0.5012, 0.5013])
    assert last_gain_index(trace, 1e-3) == 3          # 0.5012 - 0.5 >= 0.001; later wiggles < it
    xy = np.zeros((7, 2))
    p = progress_metrics(_traj(xy), np.array([0.1, 0.5, 0.96, 0.96, 0.99, 0.99, 1.0]))
    assert p["time_to_completeness_s"] == {"0.90": pytest.approx(0.4), "0.95": pytest.approx(0.4),
                                           "0.99": pytest.approx(0.8)}
    assert p["last_gain_s"] == pytest.approx(1.2)


def test_trace_and_trajectory_must_align() -> None:
    with pytest.raises(ValueError, match="rows"):
        progress_metrics(_traj(np.zeros((5, 2))), np.zeros(4))
    assert distinct_cells(np.array([[0.0, 0.0], [0.29, 0.29], [0.31, 0.0], [-0.01, 0.0]]),
                          0.3) == 3
