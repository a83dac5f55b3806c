"""Local SLAM apart from the pose graph: the divergence check, the loop-search scheduling and
the loop points' range cap (synthetic 15 × 9 m loop, 3.5 m range)."""

from __future__ import annotations

import numpy as np

from eeslam.slam.base import SlamInput
from eeslam.slam.graph import GraphSlam
from eeslam.slam.graph_options import GraphSlamOptions, with_overrides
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
