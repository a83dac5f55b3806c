"""The laser's pose in the odometry frame, estimated from a log alone (no ground truth).

A log's odometry describes the robot's base; its scans are taken by a laser mounted somewhere on
it (ROS: the ``base_link → laser`` transform; Cartographer's ``tracking_frame`` /
``published_frame``). When the laser is not at the centre of rotation, a turn on the spot moves
it along an arc, while the odometry increment says "no translation": a scan matcher that weighs
the odometry as a prior is then pulled towards the wrong motion.

Where the log does not state the mounting, it is estimated as a hand–eye calibration in SE(2)
(as in Censi et al., "Simultaneous calibration of odometry and sensor parameters for mobile
robots", IEEE T-RO 2013, with the laser motions from scan matching): every consecutive pair gives
the base's increment ``o`` (odometry) and the laser's ``s`` (scans matched with no odometry
prior, :data:`PRIOR_FREE_GRAPH`), and the laser pose ``l`` satisfies ``o ⊕ l = l ⊕ s``. The
translation part, ``(R(θ_o) − I) t_l − R(θ_l) t_s = −t_o``, is linear in
``(x_l, y_l, k cos θ_l, k sin θ_l)``; it is solved by iteratively reweighted least squares
(Huber), turns giving ``t_l`` and straight runs ``θ_l``; ``k`` (the ratio of scan-matched to
odometry translation) is reported, not applied (it is the odometry's scale, not the mounting).

By default ``θ_l`` is held at 0 (``estimate_yaw=False``): without a model of the wheels, the
mounting's yaw is confounded with the odometry's systematic heading drift on straight runs
(Intel: −1.7° from every scan, −3.7° from every 2nd), while turns fix ``t_l`` well (0.094 /
0.081 m ahead with the yaw held). Measurements: docs/ASSUMPTIONS.md, "Issue #19, seventh
pass".
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from eeslam.geometry import se2_between, se2_compose, se2_inverse

#: Overrides of ``conf/slam/graph.yaml`` for the calibration's scan matching: the odometry only
#: seeds the search window (no prior in the real-time matcher or the refinement), every scan is
#: a node, no loop search (only consecutive increments are used).
PRIOR_FREE_GRAPH: dict[str, Any] = {
    "real_time_csm.translation_delta_cost_weight": 0.0,
    "real_time_csm.rotation_delta_cost_weight": 0.0,
    "real_time_csm.rotation_sigma_scale": 0.0,
    "refinement.translation_weight": 0.0,
    "refinement.rotation_weight": 0.0,
    "motion_filter.max_time_s": 0.0,
    "loop_search.sampling_ratio": 0.0,
}


@dataclass(frozen=True)
class LaserExtrinsics:
    """The estimate: ``laser_pose`` ``[x_m, y_m, yaw_rad]`` in the odometry (base) frame."""

    laser_pose: np.ndarray
    odometry_scale: float  #: |R(θ_l)·k|: scan-matched ÷ odometry translation (not applied)
    pairs: int  #: consecutive increments used
    median_residual_m: float  #: of the translation equation, after the last reweighting

    def summary(self) -> dict[str, float | int]:
        """JSON fields (``eeslam-slam-bench``, ``results/bench/slam.json``)."""
        x, y, yaw = (float(v) for v in self.laser_pose)
        return {"laser_x_m": x, "laser_y_m": y, "laser_yaw_deg": float(np.degrees(yaw)),
                "odometry_scale": self.odometry_scale, "pairs": self.pairs,
                "median_residual_m": self.median_residual_m}


def to_laser_frame(odom_deltas: np.ndarray, laser_pose: np.ndarray) -> np.ndarray:
    """The laser's increments ``⊖l ⊕ o ⊕ l`` of base increments ``o`` (N, 3)."""
    lp = np.asarray(laser_pose, dtype=np.float64)
    return se2_compose(se2_compose(se2_inverse(lp), np.asarray(odom_deltas, np.float64)), lp)


def solve_laser_pose(odom_deltas: np.ndarray, laser_deltas: np.ndarray,
                     estimate_yaw: bool = False, iterations: int = 10,
                     huber_k: float = 1.345) -> LaserExtrinsics:
    """Hand–eye least squares of ``o_i ⊕ l = l ⊕ s_i`` over N pairs (both (N, 3)); the yaw of
    ``l`` is 0 unless ``estimate_yaw``.

    Raises ``ValueError`` with fewer than 3 pairs or when the turns cannot fix ``t_l`` (every
    ``|θ_o|`` below 0.05 rad: a robot that never turned)."""
    o = np.asarray(odom_deltas, dtype=np.float64)
    s = np.asarray(laser_deltas, dtype=np.float64)
    if o.shape != s.shape or o.ndim != 2 or o.shape[1] != 3 or o.shape[0] < 3:
        raise ValueError(f"need (N, 3) increments with N >= 3, got {o.shape} and {s.shape}")
    if not np.any(np.abs(o[:, 2]) >= 0.05):
        raise ValueError("no turn of 0.05 rad or more: the laser's offset is not observable")
    c, sn = np.cos(o[:, 2]), np.sin(o[:, 2])
    a = np.concatenate([np.stack([c - 1.0, -sn, -s[:, 0], s[:, 1]], 1),
                        np.stack([sn, c - 1.0, -s[:, 1], -s[:, 0]], 1)])
    if not estimate_yaw:
        a = a[:, :3]                      # k sin θ_l = 0
    b = -np.concatenate([o[:, 0], o[:, 1]])
    n = o.shape[0]
    w = np.ones(n)
    for _ in range(max(1, iterations)):
        ww = np.concatenate([w, w])
        x = np.linalg.lstsq(a * ww[:, None], b * ww, rcond=None)[0]
        r = a @ x - b
        rr = np.hypot(r[:n], r[n:])
        scale = huber_k * max(float(np.median(rr)) / 0.6745, 1e-6)
        w = np.sqrt(np.where(rr <= scale, 1.0, scale / np.maximum(rr, 1e-12)))
    ks = float(x[3]) if estimate_yaw else 0.0
    return LaserExtrinsics(np.array([x[0], x[1], np.arctan2(ks, x[2])]),
                           float(np.hypot(x[2], ks)), n, float(np.median(rr)))


def calibrate_laser_pose(backend: Any, log: Any, spec: Any, every: int = 1,
                         max_scans: int | None = None,
                         estimate_yaw: bool = False) -> LaserExtrinsics:
    """Feed ``log`` to ``backend`` (built with :data:`PRIOR_FREE_GRAPH`: graph SLAM that matches
    without the odometry prior) and solve for the laser pose from its consecutive increments."""
    from eeslam.slam.log_runner import run_on_log, subsample

    recs = subsample(log, every, max_scans)
    od = np.array([r.odom_pose.as_array() for r in recs])
    traj = run_on_log(backend, log, spec, max_scans=max_scans, every=every).trajectory[:, 1:]
    return solve_laser_pose(se2_between(od[:-1], od[1:]), se2_between(traj[:-1], traj[1:]),
                            estimate_yaw)
