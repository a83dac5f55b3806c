"""Cartographer's global constraint search: full-submap matching, its sampler and its gates."""

from __future__ import annotations

import math

import numpy as np

from eeslam.geometry import se2_compose
from eeslam.slam.base import SlamInput
from eeslam.slam.constraint_builder import (
    FixedRatioSampler,
    full_submap_window,
    match_full_submap,
    match_local,
)
from eeslam.slam.graph import GraphSlam
from eeslam.slam.graph_options import GraphSlamOptions, with_overrides
from eeslam.slam.probability_grid import ProbabilityGrid
from eeslam.slam.scan_points import scan_to_points, transform_points
from eeslam.slam.submaps import Submap
from eeslam.slam.synthetic import make_sequence
from eeslam.types import Pose2D


def _submap(scans, poses) -> Submap:  # type: ignore[no-untyped-def]
    g = ProbabilityGrid(0.05, poses[0, :2], 4.0, 0.7, 0.4)
    for s, p in zip(scans, poses):
        hits, misses = scan_to_points(s, 3.5, 3.5)
        ends = transform_points(p, np.vstack([hits, misses]))
        g.insert(p[:2], ends, np.r_[np.ones(len(hits), bool), np.zeros(len(misses), bool)])
    sm = Submap(0, np.array([poses[0, 0], poses[0, 1], 0.0]), g)
    sm.finish(7)
    return sm


def test_fixed_ratio_sampler() -> None:
    s = FixedRatioSampler(0.25)
    picks = [s.pulse() for _ in range(40)]
    assert sum(picks) == 10 and picks[0]
    assert not any(FixedRatioSampler(0.0).pulse() for _ in range(10))


def test_full_submap_match_needs_no_initial_pose() -> None:
    _, truth, _, scans = make_sequence(np.random.default_rng(4), laps=0.3)
    sm = _submap(scans[:15], truth[:15])
    centre, half_m = full_submap_window(sm)
    ny, nx = sm.grid.log_odds.shape
    assert half_m == 0.5 * 0.05 * max(ny, nx)
    k = 17
    hits, _ = scan_to_points(scans[k], 3.5, 3.5)
    # the local search from a pose 1.5 m / 60 degrees off cannot reach the truth ...
    far = se2_compose(truth[k], np.array([1.5, -0.8, math.radians(60.0)]))
    loc = match_local(sm, hits, far, 0.3, math.radians(10.0), 0.5)
    assert loc is None or np.hypot(*(loc[0][:2] - truth[k, :2])) > 0.5
    # ... the full-submap search (whole grid, every rotation) finds it without any guess
    m = match_full_submap(sm, hits, 0.5, iters=10)
    assert m is not None and m[1] > 0.5
    assert np.hypot(*(m[0][:2] - truth[k, :2])) < 0.08
    dyaw = (m[0][2] - truth[k, 2] + math.pi) % (2 * math.pi) - math.pi
    assert abs(dyaw) < math.radians(2.0)


def _run(**kw: float) -> GraphSlam:
    world, truth, deltas, scans = make_sequence(np.random.default_rng(2), yaw_bias_rad=0.004,
                                                step_m=0.15, laps=1.0)
    slam = GraphSlam(with_overrides(GraphSlamOptions(), {
        "real_time_csm.use_online_correlative_scan_matching": False,
        "refinement.iterations": 0, "loop_search.min_score": 2.0,  # no local loop closure
        **{f"global_search.{k}": v for k, v in kw.items()}}))
    slam.reset(world.spec, Pose2D.from_array(truth[0]), np.random.default_rng(0))
    for d, s in zip(deltas, scans):
        slam.update(SlamInput(Pose2D.from_array(d), s, s.stamp_s))
    slam.finalize()
    return slam


def test_global_search_gates_and_determinism() -> None:
    off = _run()  # constructor default: global search off
    assert off.n_global_searches == 0
    never = _run(sampling_ratio=1.0, after_n_seconds=1e9)
    assert never.n_global_searches == 0
    # every pair beyond the local distance once the time gate is open, none accepted
    rejected = _run(sampling_ratio=1.0, min_score=2.0)
    assert rejected.n_global_searches > 0 and rejected.n_global_closures == 0
    sampled = _run(sampling_ratio=0.1)
    assert 0 < sampled.n_global_searches < 0.2 * rejected.n_global_searches
    again = _run(sampling_ratio=0.1)
    assert sampled.n_global_closures == again.n_global_closures
    assert np.array_equal(sampled.trajectory(), again.trajectory())


def test_shrink_to_fit_is_exact_and_keeps_the_scan_in_the_grid() -> None:
    from eeslam.slam.scan_matching import branch_and_bound, precompute_pyramid

    _, truth, _, scans = make_sequence(np.random.default_rng(4), laps=0.3)
    sm = _submap(scans[:15], truth[:15])
    g = sm.grid
    prob = g.probability()
    hits, _ = scan_to_points(scans[17], 3.5, 3.5)
    guess = se2_compose(truth[17], np.array([0.6, 0.4, math.radians(15.0)]))
    args = (g.origin_xy, 0.05, hits, guess, 1.5, math.radians(20.0), 0.3, g.p_min)
    res = []
    for levels in (1, 6):
        pyr, pad = precompute_pyramid(prob, levels, g.p_min)
        res.append(branch_and_bound(pyr, pad, *args, shrink_to_fit=True))
    a, b = res
    assert a is not None and b is not None and abs(a.score - b.score) < 1e-9
    cells = np.floor(g.to_cells(transform_points(b.pose, hits))).astype(int)
    ny, nx = g.log_odds.shape
    assert cells.min() >= 0 and np.all(cells < [ny, nx])
    free = branch_and_bound(*precompute_pyramid(prob, 6, g.p_min), *args)
    assert free is not None and free.score >= b.score - 1e-9  # a superset of the candidates
