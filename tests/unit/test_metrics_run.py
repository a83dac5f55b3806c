"""Path metrics, cost formulas, evo trajectory error and the runner's compute_run_metrics."""

from __future__ import annotations

import copy
import json

import numpy as np
import pytest

from eeslam.metrics.cost import (
    COST_FAMILY,
    REPORTED_COST_FORMULAS,
    cost_j_per_m2,
    duration_s,
    path_length_m,
)
from eeslam.metrics.map_quality import map_quality_report
from eeslam.metrics.run_metrics import compute_run_metrics
from eeslam.metrics.trajectory import trajectory_error
from eeslam.types import FREE, OCCUPIED, UNKNOWN, GridSpec, OccupancyGrid, Pose2D
from eeslam.world.base import World


def _world() -> World:
    occ = np.zeros((20, 40), dtype=bool)
    occ[0, :] = occ[-1, :] = occ[:, 0] = occ[:, -1] = True
    return World("box", GridSpec(0.1, 0.0, 0.0, nx=40, ny=20), occ, Pose2D(1.0, 1.0, 0.0),
                 area_m2=8.0)


def _square(n_per_side: int = 10) -> np.ndarray:
    """A 1 m square walked at 0.1 m per 0.2 s step: t, x, y, yaw."""
    s = np.linspace(0, 1, n_per_side, endpoint=False)
    xy = np.concatenate([np.c_[1 + s, 1 + 0 * s], np.c_[2 + 0 * s, 1 + s],
                         np.c_[2 - s, 2 + 0 * s], np.c_[1 + 0 * s, 2 - s], [[1.0, 1.0]]])
    t = np.arange(len(xy)) * 0.2
    yaw = np.zeros(len(xy))
    return np.column_stack([t, xy, yaw])


def test_path_length_and_duration() -> None:
    tr = _square()
    assert path_length_m(tr[:, 1:3]) == pytest.approx(4.0)
    assert path_length_m(tr[:1, 1:3]) == 0.0
    assert duration_s(tr[:, 0]) == pytest.approx(8.0)
    assert duration_s(tr[:, 0], t_end_s=10.0) == pytest.approx(10.0)


def test_cost_formulas_by_hand() -> None:
    # Env-1 MC as printed: L = 25.02 m, T = 230 s, M = 99.2 %, area 5.5 x 4
    assert cost_j_per_m2("printed", 25.02, 230, 0.992, 22.0) == pytest.approx(
        (0.5 * 25.02 + 0.5 * 230 * 2) / (0.992 * 22))
    assert cost_j_per_m2("unhalved", 25.02, 230, 0.992, 22.0) == pytest.approx(
        (25.02 + 460) / 21.824)
    assert np.isnan(cost_j_per_m2("printed", 1.0, 1.0, 0.0, 22.0))
    assert set(REPORTED_COST_FORMULAS) <= set(COST_FAMILY)
    assert REPORTED_COST_FORMULAS[0] == "printed"


def test_trajectory_error_through_evo() -> None:
    true = _square()
    est = true.copy()
    est[:, 1] += 0.1  # constant 0.1 m offset
    te = trajectory_error(true, est)
    assert te.ape_rmse_m == pytest.approx(0.1)
    assert te.rpe_trans_rmse_m == pytest.approx(0.0, abs=1e-9)
    assert te.alignment == "none" and te.n_associated == len(true)
    aligned = trajectory_error(true, est, align=True)
    assert aligned.ape_rmse_m == pytest.approx(0.0, abs=1e-6)


def _maps(world: World) -> tuple[OccupancyGrid, OccupancyGrid]:
    ref = np.where(world.occupied, OCCUPIED, FREE).astype(np.int8)
    est = ref.copy()
    est[:, 30:] = UNKNOWN
    return OccupancyGrid(est, world.spec), OccupancyGrid(ref, world.spec)


def test_compute_run_metrics_values_and_purity() -> None:
    world = _world()
    true = _square()
    est = true.copy()
    est[:, 2] -= 0.05
    final, ref = _maps(world)
    phases = np.array(["explore"] * 25 + ["exploit"] * 16)
    args = (true, est, final, world)
    snapshot = copy.deepcopy((true, est, final.data, ref.data, phases))
    m = compute_run_metrics(*args, collided=False, termination="map_done",
                            phases=phases, completeness_trace=np.linspace(0, 0.8, 41))
    json.loads(json.dumps(m))  # serialisable
    for a, b in zip(snapshot, (true, est, final.data, ref.data, phases)):
        np.testing.assert_array_equal(a, b)
    assert m["path_length_m"] == pytest.approx(4.0) and m["time_s"] == pytest.approx(8.0)
    assert m["completeness"] == pytest.approx(30 / 40)  # columns 30..39 unknown, mask = all
    assert m["cost_j_per_m2"]["printed"] == pytest.approx((2.0 + 8.0) / (0.75 * 8.0))
    assert m["cost_j_per_m2"]["unhalved"] == pytest.approx((4.0 + 16.0) / (0.75 * 8.0))
    assert m["ape_rmse_m"] == pytest.approx(0.05)
    # map quality against another map is the scoring stage's (eeslam.report.scoring):
    # 162 free cells (254 -> 205) and 38 wall cells (0 -> 205) became unknown, of 800
    rep = map_quality_report(final, ref)
    assert rep["mse_map_server"] == pytest.approx((162 * 49**2 + 38 * 205**2) / 800)
    assert rep["mse_unit"] == pytest.approx(200 * 0.25 / 800)
    assert "mse" not in m
    assert m["termination"] == "map_done" and m["collided"] is False
    ex, ei = m["phases"]["explore"], m["phases"]["exploit"]
    assert ex["path_length_m"] == pytest.approx(2.4) and ex["time_s"] == pytest.approx(4.8)
    assert ex["completeness"] == pytest.approx(np.linspace(0, 0.8, 41)[24])
    assert ei["path_length_m"] == pytest.approx(1.6) and ei["time_s"] == pytest.approx(3.2)
    assert ei["cumulative_path_length_m"] == pytest.approx(4.0)
    assert ei["completeness"] == m["completeness"]
    assert ei["cumulative_cost_j_per_m2"]["printed"] == pytest.approx(
        m["cost_j_per_m2"]["printed"])


def test_without_phases_the_phase_block_is_null() -> None:
    world = _world()
    final, _ = _maps(world)
    m = compute_run_metrics(_square(), _square(), final, world, t_end_s=9.0)
    assert "mse" not in m and "psnr_db" not in m and "ssim" not in m
    assert m["phases"] is None and m["time_s"] == pytest.approx(9.0)
    assert m["ape_rmse_m"] == pytest.approx(0.0)


def test_explore_phase_without_trace_has_null_completeness() -> None:
    world = _world()
    final, _ = _maps(world)
    phases = ["explore"] * 25 + ["exploit"] * 16
    m = compute_run_metrics(_square(), _square(), final, world, phases=phases)
    assert m["phases"]["explore"]["completeness"] is None
    assert m["phases"]["explore"]["cost_j_per_m2"]["printed"] is None


def test_bad_phase_labels_are_rejected() -> None:
    world = _world()
    final, _ = _maps(world)
    with pytest.raises(ValueError, match="phase"):
        compute_run_metrics(_square(), _square(), final, world, phases=["explore"] * 3)
    with pytest.raises(ValueError, match="unknown phase"):
        compute_run_metrics(_square(), _square(), final, world, phases=["walk"] * 41)


def test_a_map_on_another_grid_is_resampled_for_completeness() -> None:
    world = _world()
    final, _ = _maps(world)
    big = np.full((24, 44), UNKNOWN, dtype=np.int8)
    big[2:22, 2:42] = final.data  # same content on a grid 2 cells larger on every side
    shifted = OccupancyGrid(big, GridSpec(0.1, -0.2, -0.2, nx=44, ny=24))
    a = compute_run_metrics(_square(), _square(), final, world)
    b = compute_run_metrics(_square(), _square(), shifted, world)
    assert b["completeness"] == pytest.approx(a["completeness"]) == pytest.approx(0.75)
