"""SLAM throttles: Cartographer's motion filter and constraint sampler, GMapping's update
thresholds, and the cached/incremental map outputs (they must equal a full re-render)."""

from __future__ import annotations

import numpy as np

from eeslam.geometry import se2_between
from eeslam.slam.base import SlamInput
from eeslam.slam.graph import GraphSlam
from eeslam.slam.rbpf import RbpfSlam
from eeslam.slam.submaps import Submap, render_submaps, to_ros
from eeslam.slam.synthetic import make_sequence
from eeslam.types import Pose2D


def test_fixed_ratio_sampler_is_exact_and_even() -> None:
    sm = Submap(0, np.zeros(3), None)  # type: ignore[arg-type]
    picks = [sm.sample(0.3) for _ in range(20)]
    assert sum(picks) == 6 and picks[0]
    assert all(sum(picks[i:i + 4]) >= 1 for i in range(0, 16, 4))  # spread, not bunched


def _feed(slam, world, truth, deltas, scans, check_every: int = 0) -> int:  # type: ignore[no-untyped-def]
    slam.reset(world.spec, Pose2D.from_array(truth[0]), np.random.default_rng(0))
    n_checks = 0
    for i, (d, s) in enumerate(zip(deltas, scans)):
        slam.update(SlamInput(Pose2D.from_array(d), s, s.stamp_s))
        if check_every and i % check_every == 0 and isinstance(slam, GraphSlam):
            _assert_render_matches_full(slam)
            n_checks += 1
    return n_checks


def _assert_render_matches_full(slam: GraphSlam) -> None:
    occ = slam.occupancy()
    assert slam.occupancy() is occ  # cached until the map changes
    done = [s for s in slam.submaps if s.finished] + slam.active
    acc, seen = render_submaps(slam.spec, done, [slam._submap_global(s) for s in done])
    full = to_ros(acc, seen, slam.opts.output.occupied_threshold,
                  slam.opts.output.free_threshold)
    # the incremental sum adds finished submaps in another order: float32 rounding only
    assert np.mean(occ.data != full) < 1e-3


def test_graph_motion_filter_tracks_every_scan_but_inserts_few() -> None:
    rng = np.random.default_rng(2)
    world, truth, deltas, scans = make_sequence(rng, yaw_bias_rad=0.002, step_m=0.05, laps=0.5)
    slam = GraphSlam(motion_filter={"max_distance_m": 0.2, "max_angle_deg": 5.0},
                     loop_search={"sampling_ratio": 0.3, "every_n_nodes": 1},
                     solver={"optimise_every_n_nodes": 20, "min_nodes_between_solves": 0},
                     submaps={"scans_per_submap": 10})
    n_checks = _feed(slam, world, truth, deltas, scans, check_every=15)
    assert n_checks > 5 and slam.n_solves > 0
    n_nodes = len(slam.node_local)
    assert 0.1 * len(scans) < n_nodes < 0.5 * len(scans)
    tr = slam.trajectory()
    assert tr.shape == (len(scans), 4)
    assert np.allclose(tr[:, 0], [s.stamp_s for s in scans])
    err = np.hypot(*(tr[:, 1:3] - truth[:, :2]).T)
    assert err.max() < 0.15
    # the dropped scans moved the pose but not the map: a scan half-way back to the last node
    # (well within the filter, wherever the last node happens to lie)
    v = slam.map_version
    back = 0.5 * se2_between(slam.local.pose, slam.local.last_node_pose)
    slam.update(SlamInput(Pose2D.from_array(back), scans[-1], scans[-1].stamp_s + 0.1))
    assert slam.map_version == v and len(slam.node_local) == n_nodes
    assert slam.trajectory().shape == (len(scans) + 1, 4)


def test_rbpf_update_thresholds_skip_scans_and_cache_the_map() -> None:
    rng = np.random.default_rng(5)
    world, truth, deltas, scans = make_sequence(rng, yaw_bias_rad=0.002, step_m=0.05, laps=0.4)
    slam = RbpfSlam(particles={"n_particles": 6},
                    update={"linear_update_m": 0.25, "angular_update_deg": 20.0})
    slam.reset(world.spec, Pose2D.from_array(truth[0]), np.random.default_rng(1))
    versions = []
    for d, s in zip(deltas, scans):
        before = slam.occupancy() if slam.started else None
        slam.update(SlamInput(Pose2D.from_array(d), s, s.stamp_s))
        versions.append(slam.map_version)
        if before is not None and versions[-1] == versions[-2]:
            assert slam.occupancy() is before  # not processed: same map object
    assert 0.1 * len(scans) < slam.n_processed < 0.5 * len(scans)
    tr = slam.trajectory()
    assert tr.shape == (len(scans), 4)
    assert np.hypot(*(tr[:, 1:3] - truth[:, :2]).T).max() < 0.2
    # the cached threshold map equals the probability thresholds of the dense log-odds
    lo = slam.maps.dense(slam.best).astype(np.float64) / 1000.0
    p = 1.0 - 1.0 / (1.0 + np.exp(lo))
    occ = slam.occupancy().data
    known = slam.maps.dense(slam.best) != -32768
    assert np.array_equal(occ == 100, known & (p > 0.65))
    assert np.array_equal(occ == 0, known & (p < 0.35))


def test_rbpf_temporal_update_processes_when_standing_still() -> None:
    rng = np.random.default_rng(5)
    world, truth, _, scans = make_sequence(rng, step_m=0.05, laps=0.1)
    slam = RbpfSlam(particles={"n_particles": 4}, update={
        "linear_update_m": 1.0, "angular_update_deg": 30.0, "temporal_update_s": 0.25})
    slam.reset(world.spec, Pose2D.from_array(truth[0]), np.random.default_rng(1))
    for i in range(10):  # robot still, scans 0.1 s apart: every 3rd is processed (> 0.25 s)
        slam.update(SlamInput(Pose2D(0.0, 0.0, 0.0), scans[0], 0.1 * i))
    assert slam.n_processed == 4
