"""The one map-update kernel: an exact cell traversal, and the same map on every storage."""

from __future__ import annotations

import numpy as np
import pytest

from eeslam.slam.grid_update import logit, scan_cells
from eeslam.slam.mapping import LogOddsConfig, insert_scan_inplace
from eeslam.slam.probability_grid import ProbabilityGrid
from eeslam.slam.scan_points import scan_to_points, transform_points
from eeslam.slam.synthetic import make_sequence
from eeslam.slam.tiled_map import LOGODDS_SCALE, UNKNOWN, TiledMaps
from eeslam.types import Pose2D


def _sampled_cells(a: np.ndarray, b: np.ndarray) -> set[tuple[int, int]]:
    """Cells under 20,000 evenly spaced points of segment ``a -> b`` (row, col)."""
    f = np.linspace(0.0, 1.0, 20_001)[:, None]
    rc = np.floor(a + f * (b - a)).astype(np.int64)
    return {(k // 1000, k % 1000) for k in np.unique(rc[:, 0] * 1000 + rc[:, 1]).tolist()}


def test_traversal_is_exact_on_random_segments() -> None:
    """Walk + end cell = every cell the segment crosses: all sampled cells are in it and it
    has exactly |d row| + |d col| + 1 cells (a 4-connected chain from start to end cell)."""
    rng = np.random.default_rng(3)
    for _ in range(100):
        a, b = rng.uniform(0.0, 40.0, 2), rng.uniform(0.0, 40.0, 2)
        stamp = np.zeros((40, 40), dtype=np.int32)
        cells, n_hit = scan_cells(a, b[None], np.array([True]), stamp, 1)
        walk = [(int(i) // 40, int(i) % 40) for i in cells]
        assert n_hit == 1 and walk[0] == tuple(np.floor(b).astype(int))
        n_expected = int(abs(np.floor(b) - np.floor(a)).sum()) + 1
        assert len(walk) == len(set(walk)) == n_expected
        assert _sampled_cells(a, b) <= set(walk)
        chain = [tuple(np.floor(a).astype(int))] if len(walk) == 1 else walk[1:] + walk[:1]
        assert all(abs(p[0] - q[0]) + abs(p[1] - q[1]) == 1 for p, q in zip(chain, chain[1:]))


def test_once_per_scan_hits_win_and_cells_outside_are_left_out() -> None:
    stamp = np.zeros((5, 8), dtype=np.int32)
    origin = np.array([2.5, 0.5])
    ends = np.array([[2.5, 3.5], [2.5, 6.5], [2.5, 12.0]])  # the 2nd and 3rd cross the 1st hit
    cells, n_hit = scan_cells(origin, ends, np.array([True, True, False]), stamp, 7)
    assert n_hit == 2 and cells[:2].tolist() == [2 * 8 + 3, 2 * 8 + 6]
    assert sorted(cells.tolist()) == list(range(16, 24))  # row 2 once each, nothing past col 7
    assert np.all(stamp[2] == 7) and stamp.sum() == 8 * 7


def test_all_storages_give_the_same_map_from_true_poses() -> None:
    """The oracle's dense grid, a submap grid and a particle's tiled map, fed the same scans
    at the true poses with the same inverse sensor model, hold the same log-odds map."""
    world, truth, _, scans = make_sequence(np.random.default_rng(0), laps=0.25)
    spec = world.spec
    res, p_hit, p_miss, p_min, p_max, no_return_m = spec.resolution_m, 0.7, 0.4, 0.12, 0.97, 3.0
    for s in scans:  # the oracle hits every finite beam; scan_to_points too when none is short
        assert not np.any(np.isfinite(s.ranges_m) & (s.ranges_m < s.range_min_m))
    cfg = LogOddsConfig(p_hit=p_hit, p_miss=p_miss, logodds_min=logit(p_min),
                        logodds_max=logit(p_max), no_return_range_m=no_return_m)
    lo, ros, stamp = cfg.new_maps(spec)
    half = max(spec.nx, spec.ny) * res / 2.0  # a submap grid on the same cells (exact in binary)
    origin = np.array([spec.origin_x_m, spec.origin_y_m])
    sub = ProbabilityGrid(res, origin + half, half, p_hit, p_miss, p_min, p_max)
    assert np.all(sub.origin_xy == origin)
    tiled = TiledMaps(1, spec.ny, spec.nx, tile=16, capacity=8)
    q = LOGODDS_SCALE
    l_int = [int(round(logit(p) * q)) for p in (p_hit, p_miss, p_min, p_max)]
    mask = np.ones(spec.shape, dtype=bool)
    for k, (pose, scan) in enumerate(zip(truth, scans), start=1):
        insert_scan_inplace(lo, ros, stamp, k, mask, spec, Pose2D.from_array(pose), scan, cfg)
        hits, misses = scan_to_points(scan, 30.0, no_return_m)
        ends = transform_points(pose, np.vstack([hits, misses]))
        is_hit = np.r_[np.ones(len(hits), bool), np.zeros(len(misses), bool)]
        sub.insert(pose[:2], ends, is_hit)
        tiled.insert(0, (pose[[1, 0]] - origin[::-1]) / res, (ends[:, ::-1] - origin[::-1]) / res,
                     is_hit, *l_int)
    assert np.all(sub.origin_xy == origin)  # it never had to grow
    touched = stamp > 0
    assert 5_000 < touched.sum() < touched.size
    sub_lo = sub.log_odds[: spec.ny, : spec.nx]
    tiled_lo = tiled.dense(0)
    assert np.array_equal(sub.known[: spec.ny, : spec.nx], touched)
    assert not sub.known[spec.ny:].any()
    assert np.array_equal(tiled_lo != UNKNOWN, touched)
    np.testing.assert_allclose(sub_lo[touched], lo[touched], atol=1e-6)
    # int16 storage: each update's delta is rounded to 1 / LOGODDS_SCALE
    tol = 0.5 / q * len(scans) + 1e-6
    np.testing.assert_allclose(tiled_lo[touched] / q, lo[touched], atol=tol)
    assert lo.max() == pytest.approx(logit(p_max), abs=1e-6)
    assert lo.min() == pytest.approx(logit(p_min), abs=1e-6)
