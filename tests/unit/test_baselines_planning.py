"""Frontier detection, inflation, A* optimality and pure pursuit (baselines.planning)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra as sp_dijkstra

from baselines.planning.astar import astar, dijkstra
from baselines.planning.costmap import CostmapConfig, cost_grid
from baselines.planning.follower import FollowerConfig, pure_pursuit
from baselines.planning.frontier import find_frontiers, frontier_mask
from eeslam.types import GridSpec, Pose2D

SPEC = GridSpec(resolution_m=0.1, origin_x_m=0.0, origin_y_m=0.0, nx=30, ny=20)


def _room() -> np.ndarray:
    """Known free room x < 1.5 m bounded by walls, unknown beyond x = 1.5 m except a wall."""
    g = np.full(SPEC.shape, -1, dtype=np.int8)
    g[:, :15] = 0
    g[0, :15] = 100
    g[-1, :15] = 100
    g[:, 0] = 100
    g[:8, 14] = 100  # wall with an opening of rows 8..19 at x = 1.45 m
    return g


def test_frontier_mask_marks_unknown_cells_next_to_free() -> None:
    g = _room()
    m = frontier_mask(g)
    assert m.dtype == np.bool_
    # column 15 is unknown and 4-adjacent to free cells only where column 14 is free (rows 8..18)
    assert np.array_equal(np.flatnonzero(m[:, 15]), np.arange(8, 19))
    assert m.sum() == 11
    assert not m[:, :15].any()


def test_find_frontiers_size_distance_and_min_size() -> None:
    g = _room()
    fr = find_frontiers(g, SPEC, (0.55, 0.55), min_frontier_size_m=0.75)
    assert len(fr) == 1
    f = fr[0]
    assert f.size == 11
    assert f.size_m == pytest.approx(1.1)
    # nearest frontier cell is (row 8, col 15): centre (1.55, 0.85)
    assert f.min_distance_m == pytest.approx(np.hypot(1.0, 0.3))
    assert f.cost == pytest.approx(3.0 * np.hypot(1.0, 0.3) * 0.1 - 1.1)
    assert find_frontiers(g, SPEC, (0.55, 0.55), min_frontier_size_m=1.2) == []


def test_frontiers_behind_walls_and_no_free_space_are_not_reachable() -> None:
    g = _room()
    g[:, 14] = 100  # close the opening
    g[5:9, 20:24] = 0  # an isolated free pocket with its own frontier
    assert find_frontiers(g, SPEC, (0.55, 0.55), min_frontier_size_m=0.1) == []
    # from inside the pocket, the pocket's frontier (perimeter of 16 cells) is found
    fr = find_frontiers(g, SPEC, (2.15, 0.65), min_frontier_size_m=0.1)
    assert len(fr) == 1 and fr[0].size == 16
    assert find_frontiers(np.full(SPEC.shape, -1, np.int8), SPEC, (0.5, 0.5)) == []


def test_frontiers_are_ranked_by_cost() -> None:
    spec = GridSpec(0.1, 0.0, 0.0, 60, 30)
    g = np.full(spec.shape, -1, dtype=np.int8)
    g[5:25, 5:55] = 0
    g[4, 4:56] = g[25, 4:56] = 100
    g[4:26, 4] = g[4:26, 55] = 100
    g[25, 8:16] = 0  # near gap, 8 cells
    g[25, 30:50] = 0  # far gap, 20 cells
    fr = find_frontiers(g, spec, (1.2, 2.0), min_frontier_size_m=0.1)
    # explore_lite's frontierCost: 3 * d * res - 1 * size * res: the size dominates ...
    assert [f.size for f in fr] == [20, 8]
    assert fr[0].cost == pytest.approx(3.0 * np.hypot(1.85, 0.65) * 0.1 - 20 * 0.1)
    assert fr[1].cost == pytest.approx(3.0 * np.hypot(0.05, 0.65) * 0.1 - 8 * 0.1)
    near = find_frontiers(g, spec, (1.2, 2.0), potential_scale=3.0, gain_scale=0.1,
                          min_frontier_size_m=0.1)
    assert [f.size for f in near] == [8, 20]  # ... the near one wins when the gain is small
    assert [f.cost for f in fr] == sorted(f.cost for f in fr)
    ring = np.full((20, 60), -1, dtype=np.int8)
    ring[5:15, 5:55] = 0
    one = find_frontiers(ring, GridSpec(0.1, 0.0, 0.0, 60, 20), (0.8, 1.0), min_frontier_size_m=0.1)
    assert len(one) == 1 and one[0].size == 2 * 50 + 2 * 10  # corners touch free cells diagonally


def _scipy_reference(cost: np.ndarray, start: tuple[int, int]) -> np.ndarray:
    """Dijkstra with scipy on the same 8-connected graph (no corner cutting)."""
    ny, nx = cost.shape
    rows, cols, w = [], [], []
    for r in range(ny):
        for c in range(nx):
            if not np.isfinite(cost[r, c]):
                continue
            for dr, dc in ((1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (1, -1), (-1, 1), (-1, -1)):
                rr, cc = r + dr, c + dc
                if not (0 <= rr < ny and 0 <= cc < nx) or not np.isfinite(cost[rr, cc]):
                    continue
                if dr and dc and not (np.isfinite(cost[rr, c]) and np.isfinite(cost[r, cc])):
                    continue
                rows.append(r * nx + c)
                cols.append(rr * nx + cc)
                w.append(np.hypot(dr, dc) * 0.5 * (cost[r, c] + cost[rr, cc]))
    g = coo_matrix((w, (rows, cols)), shape=(ny * nx, ny * nx)).tocsr()
    return np.asarray(sp_dijkstra(g, indices=start[0] * nx + start[1])).reshape(ny, nx)


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_astar_is_optimal_against_scipy_dijkstra(seed: int) -> None:
    rng = np.random.default_rng(seed)
    cost = 1.0 + 3.0 * rng.random((12, 15))
    cost[rng.random(cost.shape) < 0.25] = np.inf
    cost[0, 0] = cost[-1, -1] = 1.0
    ref = _scipy_reference(cost, (0, 0))
    dist, _ = dijkstra(cost, (0, 0))
    ok = np.isfinite(ref)
    np.testing.assert_allclose(np.where(ok, dist, -1), np.where(ok, ref, -1))
    assert np.array_equal(np.isfinite(dist), np.isfinite(ref))
    for goal in [(11, 14), (5, 7), (0, 14)]:
        path, length = astar(cost, (0, 0), goal)
        if not np.isfinite(ref[goal]):
            assert path.shape == (0, 2) and length == np.inf
            continue
        assert length == pytest.approx(ref[goal])
        assert tuple(path[0]) == (0, 0) and tuple(path[-1]) == goal
        steps = np.abs(np.diff(path, axis=0))
        assert steps.max() <= 1 and (steps.sum(axis=1) >= 1).all()
        assert np.isfinite(cost[path[:, 0], path[:, 1]]).all()


def test_astar_unreachable_goal_and_out_of_grid() -> None:
    cost = np.ones((5, 5))
    cost[:, 2] = np.inf
    path, length = astar(cost, (0, 0), (0, 4))
    assert path.shape == (0, 2) and length == np.inf
    with pytest.raises(ValueError, match="outside the grid"):
        astar(cost, (0, 0), (9, 9))


def test_cost_grid_inflates_by_lethal_radius() -> None:
    occ = np.zeros((21, 21), dtype=np.int8)
    occ[10, 10] = 100
    cfg = CostmapConfig(lethal_radius_m=0.2, inflation_radius_m=0.5)
    c = cost_grid(occ, 0.05, cfg)
    assert not np.isfinite(c[10, 10]) and not np.isfinite(c[10, 13])  # 0.15 m away
    assert np.isfinite(c[10, 14])  # 0.20 m away
    assert c[10, 14] > c[10, 18] > 1.0 and c[0, 0] == 1.0
    unk = np.full((5, 5), -1, dtype=np.int8)
    assert np.all(cost_grid(unk, 0.05, cfg) == cfg.unknown_cost)


def test_pure_pursuit_straight_turn_in_place_and_arrival() -> None:
    path = np.stack([np.linspace(0.0, 2.0, 41), np.zeros(41)], axis=1)
    cfg = FollowerConfig(speed_m_s=0.2, slow_down=False)
    cmd = pure_pursuit(path, Pose2D(0.0, 0.0, 0.0), 0, cfg, 0.22, 2.84)
    assert cmd.v_m_s == pytest.approx(0.2) and abs(cmd.w_rad_s) < 1e-9 and not cmd.arrived
    back = pure_pursuit(path, Pose2D(0.0, 0.0, np.pi), 0, cfg, 0.22, 2.84)
    assert back.v_m_s == 0.0 and abs(back.w_rad_s) == pytest.approx(cfg.max_yaw_rate_rad_s)
    left = pure_pursuit(path, Pose2D(0.5, -0.1, 0.0), 0, cfg, 0.22, 2.84)
    assert left.w_rad_s > 0.0 and left.progress > 0
    done = pure_pursuit(path, Pose2D(2.0, 0.0, 0.0), 35, cfg, 0.22, 2.84)
    assert done.arrived and done.v_m_s == 0.0
    slow = pure_pursuit(path, Pose2D(0.0, 0.0, 0.0), 0, FollowerConfig(), 0.22, 2.84, 0.2)
    assert slow.v_m_s < 0.22 * 0.5
