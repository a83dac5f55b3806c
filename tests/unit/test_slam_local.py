"""Local SLAM apart from the pose graph: the divergence check, the loop-search scheduling,
the loop points' range cap, the arc-consistent prior and the smeared matching grid (synthetic
15 × 9 m loop, 3.5 m range)."""

from __future__ import annotations

import numpy as np

from eeslam.geometry import se2_between
from eeslam.slam.base import SlamInput
from eeslam.slam.graph import GraphSlam
from eeslam.slam.graph_options import GraphSlamOptions, RealTimeCsmOptions, with_overrides
from eeslam.slam.local_slam import smear_deviation
from eeslam.slam.synthetic import make_sequence
from eeslam.types import Pose2D


def _run(overrides: dict, laps: float = 1.0) -> tuple[GraphSlam, np.ndarray]:
    world, truth, deltas, scans = make_sequence(np.random.default_rng(2), yaw_bias_rad=0.004,
                                                step_m=0.15, laps=laps)
    slam = GraphSlam(with_overrides(GraphSlamOptions(), overrides))
    slam.reset(world.spec, Pose2D.from_array(truth[0]), np.random.default_rng(0))
    for d, s in zip(deltas, scans):
        slam.update(SlamInput(Pose2D.from_array(d), s, s.stamp_s))
    slam.finalize()
    return slam, truth


def test_divergence_check_falls_back_to_the_prediction() -> None:
    # no correlative match can score 1.1: every scan keeps the odometry prediction
    slam, _ = _run({"divergence.min_score": 1.1, "loop_search.min_score": 2.0}, laps=0.3)
    n = len(slam.trajectory())
    assert slam.n_diverged == n - 1  # every scan but the first (no submap to match yet)
    odo, _ = _run({"real_time_csm.use_online_correlative_scan_matching": False,
                   "refinement.iterations": 0, "loop_search.min_score": 2.0}, laps=0.3)
    assert np.allclose(slam.trajectory(), odo.trajectory())
    ok, _ = _run({"loop_search.min_score": 2.0}, laps=0.3)
    assert ok.n_diverged == 0 and not np.allclose(ok.trajectory(), odo.trajectory())


def test_failed_loop_searches_are_not_repeated_until_the_node_moved() -> None:
    wide = {"loop_search.max_distance_m": 8.0, "loop_search.max_distance_range_fraction": 10.0,
            "loop_search.min_score": 2.0}  # every search fails
    always, _ = _run({**wide, "loop_search.retry_after_m": 0.0})
    assert always.n_loop_skipped == 0 and always.n_loop_searches > 20
    sched, _ = _run({**wide, "loop_search.retry_after_m": 1.0})
    assert sched.n_loop_skipped > 0
    assert sched.n_loop_searches < 0.8 * always.n_loop_searches
    never, _ = _run({**wide, "loop_search.retry_after_m": 1e9})
    assert never.n_loop_searches <= sched.n_loop_searches


def test_loop_points_beyond_the_range_cap_are_dropped() -> None:
    slam, _ = _run({"loop_search.min_score": 2.0}, laps=0.2)
    far = slam.node_points[3]
    r = np.hypot(far[:, 0], far[:, 1])
    capped = GraphSlam(with_overrides(slam.opts, {"loop_search.max_point_range_m": 2.0,
                                                  "loop_search.voxel_filter_m": 0.0}))
    capped.node_points = slam.node_points
    pts = capped._loop_points(3)
    assert pts.shape[0] == int((r <= 2.0).sum()) < far.shape[0]


def test_arc_corrected_translation_turns_the_chord_by_half_the_heading_fix() -> None:
    from eeslam.geometry import se2_compose
    from eeslam.slam.local_slam import arc_corrected_translation

    pose = np.array([1.0, 2.0, 0.3])
    # a true arc: 2 m turning 0.4 rad has its chord 0.2 rad off the start heading; odometry
    # that over-reports the turn by 0.1 rad puts the chord 0.25 rad off and the heading at 0.5
    chord, phi, bias = 2.0 * np.sin(0.2) / 0.2, 0.4, 0.1
    truth = se2_compose(pose, [chord * np.cos(phi / 2), chord * np.sin(phi / 2), phi])
    odom = np.array([chord * np.cos((phi + bias) / 2), chord * np.sin((phi + bias) / 2),
                     phi + bias])
    assert np.allclose(arc_corrected_translation(pose, odom, -bias, 0.5), truth[:2])
    assert np.allclose(arc_corrected_translation(pose, odom, -bias, 0.0),
                       se2_compose(pose, odom)[:2])


def test_local_slam_centres_its_translation_prior_on_the_arc_corrected_prediction() -> None:
    # a prior so stiff that the translation lands on its centre: with odometry whose heading
    # error accrues along the path (chord off by half of it), the matcher fixes the heading and
    # the arc-corrected centre then holds the true translation, the plain one the odometry's
    # (the smear off: its coarser heading fix on these clean scans is not what is tested)
    from eeslam.sim.lidar import build_cast_grid, cast_rays
    from eeslam.sim.testing import multi_room_world
    from eeslam.slam.synthetic import loop_path
    from eeslam.types import Scan

    world = multi_room_world(0.05)
    truth = loop_path(0.6, 1.0)
    angles = np.radians(np.arange(180) - 90.0)
    ranges = cast_rays(build_cast_grid(world.occupied, world.spec), truth, angles, 3.5)
    true_d = se2_between(truth[:-1], truth[1:])
    bias = 0.06                                        # rad per increment, accrued on the way
    c, s = np.cos(bias / 2), np.sin(bias / 2)
    odo = np.column_stack([c * true_d[:, 0] - s * true_d[:, 1],
                           s * true_d[:, 0] + c * true_d[:, 1], true_d[:, 2] + bias])

    def online_error(fraction: float) -> float:
        slam = GraphSlam(with_overrides(GraphSlamOptions(), {
            "refinement.arc_correction_fraction": fraction, "loop_search.min_score": 2.0,
            "refinement.translation_weight": 1e4, "refinement.prior_reference_period_s": 0.0,
            "real_time_csm.smear_deviation_per_m": 0.0}))
        slam.reset(world.spec, Pose2D.from_array(truth[0]), np.random.default_rng(0))
        poses = [truth[0]]
        for i, d in enumerate(odo):
            scan = Scan(ranges[i + 1], -np.pi / 2, np.radians(1.0), 0.12, 3.5, float(i + 1))
            slam.update(SlamInput(Pose2D.from_array(d), scan, scan.stamp_s))
            poses.append(slam.pose.as_array())
        err = se2_between(true_d, se2_between(np.array(poses[:-1]), np.array(poses[1:])))
        return float(np.hypot(err[:, 0], err[:, 1]).mean())

    plain, arc = online_error(0.0), online_error(0.5)
    lateral = float(np.mean(np.hypot(*true_d[:, :2].T))) * np.sin(bias / 2)
    assert plain > 0.7 * lateral and arc < 0.3 * plain, (arc, plain, lateral)


def test_smear_grows_with_the_motion_and_stops_at_its_maximum() -> None:
    o = RealTimeCsmOptions(smear_deviation_m=0.01, smear_deviation_per_m=0.08,
                           max_smear_deviation_m=0.2)
    assert smear_deviation(o, np.array([0.0, 0.0, 1.0])) == 0.01  # turning on the spot
    assert np.isclose(smear_deviation(o, np.array([0.6, 0.8, 0.0])), 0.09)
    assert smear_deviation(o, np.array([5.0, 0.0, 0.0])) == 0.2
    assert smear_deviation(RealTimeCsmOptions(smear_deviation_per_m=0.0),
                           np.array([2.0, 0.0, 0.0])) == 0.0


def _sparse_rotation_errors_deg(per_m: float) -> np.ndarray:
    """Local increments' heading errors (deg) for scans 1.5 m apart with 5 cm range noise and
    an odometry heading error of 0.12 rad per step, over three draws (no loop closure)."""
    errs = []
    for seed in (0, 1, 2):
        rng = np.random.default_rng(seed)
        world, truth, deltas, scans = make_sequence(rng, yaw_bias_rad=0.0, step_m=1.5,
                                                    laps=1.0, noise_std_m=0.05)
        deltas = deltas.copy()
        deltas[1:, 2] += rng.normal(0.0, 0.12, len(deltas) - 1)
        slam = GraphSlam(with_overrides(GraphSlamOptions(), {
            "real_time_csm.smear_deviation_per_m": per_m, "loop_search.min_score": 2.0}))
        slam.reset(world.spec, Pose2D.from_array(truth[0]), np.random.default_rng(0))
        local = []
        for d, s in zip(deltas, scans):
            slam.update(SlamInput(Pose2D.from_array(d), s, s.stamp_s))
            local.append(slam.local.pose.copy())
        est = np.array(local)
        e = se2_between(se2_between(truth[:-1], truth[1:]), se2_between(est[:-1], est[1:]))
        errs.append(np.degrees(np.abs(e[:, 2])))
    return np.concatenate(errs)


def test_smeared_grid_keeps_sparse_noisy_scans_on_the_right_rotation() -> None:
    # one-cell walls drawn from a few noisy scans give the unsmeared search a flat, spiky
    # score; the smeared grid has a basin at the true rotation (Intel x 2 in ASSUMPTIONS)
    plain = _sparse_rotation_errors_deg(0.0)
    smeared = _sparse_rotation_errors_deg(GraphSlamOptions().real_time_csm.smear_deviation_per_m)
    assert plain.max() > 8.0 and smeared.max() < 5.0
    assert smeared.mean() < 0.6 * plain.mean()
