"""MC coverage planning: visibility, greedy set cover, 2-opt tour."""

from __future__ import annotations

import numpy as np

from baselines.mc.coverage import greedy_cover, tour_order, visible_cells
from eeslam.types import GridSpec


def test_visible_cells_stop_at_the_first_wall() -> None:
    spec = GridSpec(0.1, 0.0, 0.0, 20, 10)
    occ = np.zeros(spec.shape, dtype=bool)
    occ[:, 10] = True  # a full-height wall at x = 1.0..1.1 m
    (vis,) = visible_cells(occ, spec, np.array([[0.55, 0.55]]), 3.0, 360)
    cols = vis % spec.nx
    assert cols.max() == 10  # the wall itself is seen, nothing behind it
    assert np.isin(np.arange(10) * spec.nx + 10, vis).all()
    (short,) = visible_cells(occ, spec, np.array([[0.55, 0.55]]), 0.3, 360)
    assert (short % spec.nx).max() <= 8


def test_greedy_cover_picks_the_biggest_sets_first() -> None:
    sets = [np.array([0, 1, 2]), np.array([0, 1, 2, 3, 4, 5]), np.array([6, 7]), np.array([5, 6])]
    chosen = greedy_cover(sets, np.arange(8), target_coverage=1.0, min_gain=1, limit=10)
    assert chosen == [1, 2]
    partial = greedy_cover(sets, np.arange(8), target_coverage=0.5, min_gain=1, limit=10)
    assert partial == [1]


def test_two_opt_untangles_a_crossing_tour() -> None:
    pts = np.array([[0, 0], [0, 1], [1, 1], [1, 0], [0.5, -0.2], [0.5, 1.2]], dtype=float)
    d = np.hypot(*(pts[:, None, :] - pts[None, :, :]).transpose(2, 0, 1))
    order = tour_order(d, rounds=20)
    assert order[0] == 0 and sorted(order.tolist()) == list(range(6))
    closed = np.append(order, 0)
    length = d[closed[:-1], closed[1:]].sum()
    # the optimal closed tour of these six points is their convex-hull order
    hull = np.array([0, 1, 5, 2, 3, 4, 0])
    assert length <= d[hull[:-1], hull[1:]].sum() + 1e-9


def test_known_map_localiser_recovers_a_pose_offset() -> None:
    from baselines.mc.localiser import LocaliserConfig, likelihood_field_m, match_scan
    from eeslam.sim.lidar import beam_angles, build_cast_grid, cast_rays
    from eeslam.types import Pose2D, Scan
    from eeslam.world.base import World

    spec = GridSpec(0.05, 0.0, 0.0, 80, 60)
    occ = np.zeros(spec.shape, dtype=bool)
    occ[:2, :] = occ[-2:, :] = occ[:, :2] = occ[:, -2:] = True
    occ[20:30, 40:44] = True  # a pillar breaks the symmetry
    world = World("room", spec, occ, Pose2D(1.0, 1.0, 0.0), 12.0)
    true = np.array([1.2, 1.1, 0.3])
    ang = beam_angles(360)
    ranges = cast_rays(build_cast_grid(occ, spec), true, ang, 3.5)[0]
    scan = Scan(np.where(ranges < 3.5, ranges, np.inf), 0.0, 2 * np.pi / 360, 0.12, 3.5)
    guess = true + np.array([0.03, -0.03, 0.02])
    cfg = LocaliserConfig(window_m=0.04, window_rad=0.03, n_steps=9)
    best = match_scan(likelihood_field_m(world), world, guess, scan, cfg)
    assert np.hypot(*(best[:2] - true[:2])) < 0.015
    assert abs(best[2] - true[2]) < 0.01


def test_known_map_localiser_stays_at_the_prediction_along_a_featureless_corridor() -> None:
    """Along a corridor the scan match is flat in x; the motion prior keeps the belief at the
    prediction, where the prior-less matcher slid to the edge of its window every step."""
    from baselines.mc.localiser import LocaliserConfig, likelihood_field_m, match_scan
    from eeslam.sim.lidar import beam_angles, build_cast_grid, cast_rays
    from eeslam.types import Pose2D, Scan
    from eeslam.world.base import World

    spec = GridSpec(0.05, 0.0, 0.0, 400, 24)             # 20 m x 1.2 m, the ends out of range
    occ = np.zeros(spec.shape, dtype=bool)
    occ[:2, :] = occ[-2:, :] = occ[:, :2] = occ[:, -2:] = True
    world = World("corridor", spec, occ, Pose2D(10.0, 0.6, 0.0), 24.0)
    true = np.array([10.0, 0.6, 0.0])
    ang = beam_angles(360)
    ranges = cast_rays(build_cast_grid(occ, spec), true, ang, 3.5)[0]
    scan = Scan(np.where(ranges < 3.5, ranges, np.inf), 0.0, 2 * np.pi / 360, 0.12, 3.5)
    field = likelihood_field_m(world)
    with_prior = match_scan(field, world, true, scan, LocaliserConfig())
    without = match_scan(field, world, true, scan, LocaliserConfig(prior_cost_m2=0.0))
    assert abs(with_prior[0] - true[0]) < 1e-9
    assert abs(without[0] - true[0]) > 0.01
