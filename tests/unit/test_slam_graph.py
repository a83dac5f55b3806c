"""Graph SLAM: scan matching, loop closure on a simulated loop, covariance, map output."""

from __future__ import annotations

import math

import numpy as np
import pytest

from eeslam.geometry import se2_compose, se2_inverse
from eeslam.slam.base import SlamBackend, SlamInput
from eeslam.slam.graph import GraphSlam
from eeslam.slam.graph_options import GraphSlamOptions, with_overrides
from eeslam.slam.pose_graph import PoseGraph, make_noise
from eeslam.slam.probability_grid import ProbabilityGrid
from eeslam.slam.scan_matching import branch_and_bound, precompute_pyramid, refine_pose
from eeslam.slam.scan_points import scan_to_points, transform_points
from eeslam.slam.synthetic import make_sequence
from eeslam.types import Pose2D


def _grid_from(scans, poses) -> ProbabilityGrid:
    g = ProbabilityGrid(0.05, poses[0, :2], 4.0, 0.7, 0.4)
    for s, p in zip(scans, poses):
        hits, misses = scan_to_points(s, 3.5, 3.5)
        ends = transform_points(p, np.vstack([hits, misses]))
        g.insert(p[:2], ends, np.r_[np.ones(len(hits), bool), np.zeros(len(misses), bool)])
    return g


def test_scan_matching_recovers_known_offset() -> None:
    rng = np.random.default_rng(1)
    _, truth, _, scans = make_sequence(rng, laps=0.3)
    g = _grid_from(scans[:10], truth[:10])
    k = 12
    hits, _ = scan_to_points(scans[k], 3.5, 3.5)
    offset = np.array([0.18, -0.12, math.radians(6.0)])
    guess = se2_compose(truth[k], offset)
    pyr, pad = precompute_pyramid(g.probability(), 5, g.p_min)
    m = branch_and_bound(pyr, pad, g.origin_xy, 0.05, hits, guess, 0.3, math.radians(10), 0.3,
                         g.p_min)
    assert m is not None
    assert np.hypot(*(m.pose[:2] - truth[k, :2])) < 0.06
    assert abs(m.pose[2] - truth[k, 2]) < math.radians(1.5)
    fine = refine_pose(g.probability(), g.origin_xy, 0.05, hits, m.pose, m.pose, 1.0, 0.0,
                       0.0, 20, g.p_min)
    assert np.hypot(*(fine[:2] - truth[k, :2])) < 0.03
    assert abs(fine[2] - truth[k, 2]) < math.radians(1.0)
    # brute force (one level) finds the same discrete optimum as branch and bound
    pyr1, pad1 = precompute_pyramid(g.probability(), 1, g.p_min)
    b = branch_and_bound(pyr1, pad1, g.origin_xy, 0.05, hits, guess, 0.3, math.radians(10),
                         0.3, g.p_min)
    assert b is not None and abs(b.score - m.score) < 1e-6


def test_a_prior_that_rules_out_every_other_rotation_keeps_the_predicted_heading() -> None:
    # exp(-(w |dθ|)²) would underflow to 0 off the predicted rotation; the penalty's floor
    # keeps the bound finite (no division by zero) and the match keeps the predicted heading
    rng = np.random.default_rng(1)
    _, truth, _, scans = make_sequence(rng, laps=0.3)
    g = _grid_from(scans[:10], truth[:10])
    hits, _ = scan_to_points(scans[12], 3.5, 3.5)
    guess = se2_compose(truth[12], np.array([0.1, 0.0, math.radians(4.0)]))
    pyr, pad = precompute_pyramid(g.probability(), 5, g.p_min)
    free = branch_and_bound(pyr, pad, g.origin_xy, 0.05, hits, guess, 0.3, math.radians(10),
                            0.3, g.p_min)
    held = branch_and_bound(pyr, pad, g.origin_xy, 0.05, hits, guess, 0.3, math.radians(10),
                            0.3, g.p_min, 0.0, 1e6)
    assert free is not None and abs(free.pose[2] - truth[12, 2]) < math.radians(1.5)
    assert held is not None and held.pose[2] == pytest.approx(guess[2])
    assert np.hypot(*(held.pose[:2] - guess[:2])) > 0.03  # translation still searched


def _run(slam: GraphSlam, world, truth, deltas, scans) -> np.ndarray:
    slam.reset(world.spec, Pose2D.from_array(truth[0]), np.random.default_rng(0))
    traces = []
    for d, s in zip(deltas, scans):
        slam.update(SlamInput(Pose2D.from_array(d), s, s.stamp_s))
        traces.append(np.trace(slam.covariance[:2, :2]))
    slam.finalize()
    return np.array(traces)


def test_loop_closure_cuts_drift_on_simulated_loop() -> None:
    rng = np.random.default_rng(2)
    world, truth, deltas, scans = make_sequence(rng, yaw_bias_rad=0.006, step_m=0.15)
    # odometry-only local SLAM, every scan a node, every finished submap within 8 m searched
    # at every 3rd node (no retry scheduling), solved every 30 nodes and 5 after a closure:
    # the loop-closure mechanics alone (the shipped sampling is tested on Intel and in the sim);
    # odometry-only drift reaches ~30 deg here, beyond the shipped 15 deg window, and bends the
    # submaps themselves, so window and loop sigmas are the issue-#3 ones (docs/ASSUMPTIONS.md,
    # issue #19 third pass: with the shipped ones it ends 0.34-1.48 m off), fixed (no
    # sigma-scaled window: the local sigmas do not model an odometry-only chain's yaw bias)
    base = with_overrides(GraphSlamOptions(), {
        "real_time_csm.use_online_correlative_scan_matching": False,
        "refinement.iterations": 0, "submaps.scans_per_submap": 20,
        "motion_filter.max_distance_m": 0.0, "motion_filter.max_angle_deg": 0.0,
        "loop_search.every_n_nodes": 3, "loop_search.sampling_ratio": 1.0,
        "loop_search.max_searches_per_node": 0, "loop_search.retry_after_m": 0.0,
        "solver.optimise_every_n_nodes": 30, "solver.min_nodes_between_solves": 5,
        "loop_search.max_distance_m": 8.0, "loop_search.max_distance_range_fraction": 10.0,
        "loop_search.linear_search_window_m": 5.0, "loop_search.angular_search_window_deg": 30.0,
        "loop_search.window_sigmas": 0.0, "solver.loop_sigmas": (0.05, 0.05, 0.02)})
    closed = GraphSlam(base)
    traces = _run(closed, world, truth, deltas, scans)
    open_ = GraphSlam(base, loop_search={"min_score": 2.0})  # no loop closure can pass
    _run(open_, world, truth, deltas, scans)
    assert isinstance(closed, SlamBackend)
    assert closed.n_loop_closures > 0 and open_.n_loop_closures == 0
    err_c = np.hypot(*(closed.trajectory()[:, 1:3] - truth[:, :2]).T)
    err_o = np.hypot(*(open_.trajectory()[:, 1:3] - truth[:, :2]).T)
    assert err_o[-1] > 0.5
    assert err_c[-1] < 0.3 * err_o[-1]
    assert err_c.mean() < 0.5 * err_o.mean()
    # the pose covariance grows with distance travelled and drops when loops close
    assert np.all(traces > 0)
    peak = int(np.argmax(traces))
    assert traces[peak:].min() < 0.5 * traces[peak]
    cov = closed.covariance
    assert cov.shape == (3, 3) and np.allclose(cov, cov.T)
    assert np.all(np.linalg.eigvalsh(cov) > 0)


@pytest.mark.slow
def test_full_graph_slam_tracks_the_loop() -> None:
    rng = np.random.default_rng(3)
    world, truth, deltas, scans = make_sequence(rng, yaw_bias_rad=0.004)
    slam = GraphSlam()
    traces = _run(slam, world, truth, deltas, scans)
    tr = slam.trajectory()
    err = np.hypot(*(tr[:, 1:3] - truth[:, :2]).T)
    assert err.max() < 0.15
    occ = slam.occupancy()
    assert occ.data.shape == world.spec.shape
    # occupied cells of the map lie on (or next to) true walls
    from scipy.ndimage import binary_dilation

    walls = binary_dilation(world.occupied, iterations=2)
    hit = occ.data == 100
    assert hit.sum() > 200 and (walls[hit]).mean() > 0.9
    assert set(np.unique(occ.data)).issubset({-1, 0, 100})
    assert traces.min() < traces.max()


def test_covariance_shrinks_as_constraints_are_added() -> None:
    pg = PoseGraph()
    step = np.array([1.0, 0.0, math.pi / 2])
    noise = make_noise(np.array([0.05, 0.05, 0.02]))
    pose = np.zeros(3)
    pg.add_variable(0, pose)
    pg.add_prior(0, pose, np.array([1e-3, 1e-3, 1e-4]))
    for i in range(1, 8):
        pose = se2_compose(pose, step)
        pg.add_variable(i, pose)
        pg.add_between(i - 1, i, step, noise)
    pg.optimise()
    before = np.linalg.det(pg.marginal(7))
    pg.add_between(3, 7, se2_compose(se2_inverse(pg.pose(3)), pg.pose(7)), noise)
    pg.optimise()
    mid = np.linalg.det(pg.marginal(7))
    pg.add_between(0, 7, pg.pose(7), noise)
    pg.optimise()
    after = np.linalg.det(pg.marginal(7))
    assert mid < 0.5 * before
    assert after < mid


def test_pyramid_level_h_is_the_max_over_each_2h_window() -> None:
    """Eq. (14): level ``h`` at ``(r, c)`` is the max of the padded quantised grid over
    ``[r, r + 2^h) x [c, c + 2^h)`` (clipped at the far edges)."""
    from eeslam.slam.scan_matching import quantise

    rng = np.random.default_rng(2)
    prob = rng.random((23, 31)).astype(np.float32)
    pyr, pad = precompute_pyramid(prob, 4, 0.12)
    assert pad == 8 and pyr.shape == (4, 23 + 16, 31 + 16)
    base = np.pad(quantise(prob), pad, constant_values=quantise(0.12))
    assert np.array_equal(pyr[0], base)
    for h in range(1, 4):
        w = 2**h
        for r in range(0, base.shape[0], 3):
            for c in range(0, base.shape[1], 5):
                assert pyr[h, r, c] == base[r:r + w, c:c + w].max()
