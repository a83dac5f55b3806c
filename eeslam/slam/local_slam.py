"""Cartographer's local trajectory builder (Hess et al., ICRA 2016, §IV), one object.

Per scan: extrapolate the pose with the odometry increment; correct it by real-time correlative
scan matching against the matching (oldest active) submap — branch and bound over a window that
grows with the odometry motion since the last scan (:func:`search_window`), on the submap's grid
with its walls smeared by a Gaussian that also grows with that motion (:func:`smear_deviation`,
Karto's correlation-grid smear; nil for dense scans) — then refine it by
least squares on the bilinearly interpolated probability grid (Eq. 13) with the odometry
prediction as a prior whose weight falls with the time (or distance) since the last scan
(:func:`prior_weights`); a divergence check falls back to the correlative match (refinement
left the window) or to the prediction (correlative score below ``divergence.min_score``). Then,
unless Cartographer's motion filter finds the scan too close to the last node, insert it into
the two active submaps. The pose graph (:mod:`eeslam.slam.graph`) sees only the
:class:`LocalResult` of each scan.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from eeslam.geometry import wrap_angle
from eeslam.slam.graph_options import GraphSlamOptions, RealTimeCsmOptions, RefinementOptions
from eeslam.slam.probability_grid import ProbabilityGrid
from eeslam.slam.scan_matching import branch_and_bound, precompute_pyramid, refine_pose, smear_grid
from eeslam.slam.scan_points import transform_points
from eeslam.slam.submaps import Submap


def search_window(opts: RealTimeCsmOptions, odom_delta: np.ndarray) -> tuple[float, float]:
    """Linear (m) and angular (rad) half-windows of the real-time matcher for an odometry
    increment ``odom_delta`` (3,) since the last scan: the rest window plus a part proportional
    to the motion, clipped to the maxima."""
    d = math.hypot(float(odom_delta[0]), float(odom_delta[1]))
    dth = abs(float(wrap_angle(odom_delta[2])))
    lin = min(opts.linear_search_window_m + opts.linear_window_per_m * d,
              opts.max_linear_search_window_m)
    ang_deg = (opts.angular_search_window_deg + math.degrees(opts.angular_window_per_rad * dth)
               + opts.angular_window_deg_per_m * d)
    return lin, math.radians(min(ang_deg, opts.max_angular_search_window_deg))


def smear_deviation(opts: RealTimeCsmOptions, odom_delta: np.ndarray) -> float:
    """Standard deviation (m) of the Gaussian that smears the matching grid's walls for an
    odometry increment ``odom_delta``: the rest value plus a part per metre of travel, at most
    ``max_smear_deviation_m`` (0: no smear)."""
    d = math.hypot(float(odom_delta[0]), float(odom_delta[1]))
    return min(opts.smear_deviation_m + opts.smear_deviation_per_m * d,
               opts.max_smear_deviation_m)


def delta_cost_weights(opts: RealTimeCsmOptions, odom_delta: np.ndarray) -> tuple[float, float]:
    """Translation (1/m) and rotation (1/rad) delta cost weights of the real-time matcher for
    the odometry increment ``odom_delta`` (3,): Cartographer's fixed weights, the rotation one
    raised to ``1 / (scale · sigma)`` with ``sigma`` the increment's expected heading error
    (``rotation_sigma_scale`` 0: fixed weights only)."""
    w_t, w_r = opts.translation_delta_cost_weight, opts.rotation_delta_cost_weight
    if opts.rotation_sigma_scale > 0:
        d = math.hypot(float(odom_delta[0]), float(odom_delta[1]))
        dth = abs(float(wrap_angle(odom_delta[2])))
        sigma = max(opts.rotation_sigma_per_rad * dth + opts.rotation_sigma_per_m * d,
                    math.radians(opts.min_rotation_sigma_deg))
        w_r = max(w_r, 1.0 / (opts.rotation_sigma_scale * sigma))
    return w_t, w_r


def prior_weights(opts: RefinementOptions, dt_s: float, distance_m: float = 0.0
                  ) -> tuple[float, float]:
    """Translation and rotation prior weights for scans ``dt_s`` apart after ``distance_m`` of
    odometry travel: the configured weights over ``sqrt(max(1, dt / ref_t, d / ref_d))``
    (odometry error as a random walk in time or distance; a reference of 0 is left out)."""
    ratio = 1.0
    if opts.prior_reference_period_s > 0:
        ratio = max(ratio, dt_s / opts.prior_reference_period_s)
    if opts.prior_reference_distance_m > 0:
        ratio = max(ratio, distance_m / opts.prior_reference_distance_m)
    k = 1.0 / math.sqrt(ratio)
    return opts.translation_weight * k, opts.rotation_weight * k


def arc_corrected_translation(pose: np.ndarray, odom_delta: np.ndarray, heading_fix_rad: float,
                              fraction: float) -> np.ndarray:
    """Where ``pose ⊕ odom_delta`` lands (x, y) when the increment's translation is turned by
    ``fraction · heading_fix_rad``: a heading error that accrued uniformly along the increment's
    path turns its chord by half of it (``fraction`` 0.5); 0 gives the plain prediction."""
    a = fraction * heading_fix_rad
    c, s = math.cos(a), math.sin(a)
    tx, ty = float(odom_delta[0]), float(odom_delta[1])
    tx, ty = c * tx - s * ty, s * tx + c * ty
    cp, sp = math.cos(float(pose[2])), math.sin(float(pose[2]))
    return np.array([pose[0] + cp * tx - sp * ty, pose[1] + sp * tx + cp * ty])


@dataclass(frozen=True)
class LocalResult:
    """One scan through local SLAM: its local pose, whether it became a node (inserted), the
    voxel-filtered hit points ``(n, 2)`` (robot frame), the submaps it went into, the submap
    it started (if any) and whether the matcher's divergence check fired."""

    pose: np.ndarray
    inserted: bool
    points: np.ndarray
    submaps: tuple[Submap, ...]
    new_submap: Submap | None
    diverged: bool


class LocalSlam:
    """Submaps, real-time matching and the motion filter in the local (odometry-like) frame."""

    def __init__(self, opts: GraphSlamOptions) -> None:
        self.opts = opts
        self.reset(np.zeros(3))

    def reset(self, initial_pose: np.ndarray) -> None:
        self.pose = np.asarray(initial_pose, dtype=np.float64).copy()
        self.submaps: list[Submap] = []
        self.active: list[Submap] = []
        self.last_node_pose: np.ndarray | None = None
        self.last_node_t_s = -math.inf
        self.last_t_s: float | None = None
        self.scan_range_m = self.opts.range.max_range_m
        self.n_diverged = 0

    # ---- matching -------------------------------------------------------------------------
    def match(self, predicted: np.ndarray, pts: np.ndarray, odom_delta: np.ndarray,
              dt_s: float) -> tuple[np.ndarray, bool]:
        """Scan-to-submap match of robot-frame points ``pts`` from ``predicted``; returns the
        pose and whether the divergence check fired."""
        o = self.opts
        csm, ref, div = o.real_time_csm, o.refinement, o.divergence
        if not self.active:
            return predicted, False
        g = self.active[0].grid
        lin, ang = (search_window(csm, odom_delta) if csm.use_online_correlative_scan_matching
                    else (0.0, 0.0))
        iters = ref.iterations
        if g.n_inserted == 0 or pts.shape[0] < 3 or (iters == 0 and lin <= 0 and ang <= 0):
            return predicted, False
        world = transform_points(predicted, pts)
        margin = (lin + (2**csm.levels + 2) * g.resolution_m
                  + np.max(np.abs(pts)) * math.sin(ang))
        unknown = csm.unknown_probability
        raw, known, origin = g.window_known(world.min(axis=0) - margin,
                                            world.max(axis=0) + margin, copy=False)
        start = predicted
        if lin > 0 or ang > 0:
            grid = smear_grid(raw, known, unknown, smear_deviation(csm, odom_delta),
                              g.resolution_m)  # every cell known, unknown ones at p_min
            pyr, pad = precompute_pyramid(grid, csm.levels, unknown)
            m = branch_and_bound(pyr, pad, origin, g.resolution_m, pts, predicted, lin, ang,
                                 0.0, unknown, *delta_cost_weights(csm, odom_delta))
            if m is None or m.score < div.min_score:
                self.n_diverged += 1
                return predicted, True
            start = m.pose
        if iters == 0:
            return start, False
        w_t, w_r = prior_weights(ref, dt_s, math.hypot(odom_delta[0], odom_delta[1]))
        # Cartographer: translation prior at the prediction, rotation prior at the CSM result;
        # ours: the prediction's translation turned by a fraction of the heading correction
        xy = arc_corrected_translation(self.pose, odom_delta,
                                       float(wrap_angle(start[2] - predicted[2])),
                                       ref.arc_correction_fraction)
        prior = np.array([xy[0], xy[1], start[2]])
        prob = np.where(known, raw, np.float32(ref.unknown_probability))
        out = refine_pose(prob, origin, g.resolution_m, pts, start, prior,
                          ref.occupied_space_weight, w_t, w_r, iters, ref.unknown_probability)
        exit_m = div.max_refinement_exit_cells * g.resolution_m
        if (math.hypot(out[0] - predicted[0], out[1] - predicted[1]) > lin + exit_m
                or abs(float(wrap_angle(out[2] - predicted[2])))
                > ang + math.radians(div.max_refinement_exit_deg)):
            self.n_diverged += 1
            return start, True
        return out, False

    # ---- motion filter and insertion ------------------------------------------------------
    def similar(self, pose: np.ndarray, t_s: float) -> bool:
        """Cartographer's ``MotionFilter::IsSimilar`` against the last node; off when both the
        distance and the angle threshold are 0."""
        mf = self.opts.motion_filter
        last = self.last_node_pose
        if last is None or (mf.max_distance_m <= 0.0 and mf.max_angle_deg <= 0.0):
            return False
        return (t_s - self.last_node_t_s <= mf.max_time_s
                and math.hypot(pose[0] - last[0], pose[1] - last[1]) <= mf.max_distance_m
                and abs(float(wrap_angle(pose[2] - last[2]))) <= math.radians(mf.max_angle_deg))

    def _insert(self, pose: np.ndarray, hits: np.ndarray, misses: np.ndarray, node: int
                ) -> tuple[tuple[Submap, ...], Submap | None]:
        so = self.opts.submaps
        new: Submap | None = None
        if not self.active or self.active[-1].grid.n_inserted >= max(2, so.scans_per_submap) // 2:
            half_m = min(self.opts.range.max_range_m, self.scan_range_m + 0.5, 10.0)
            grid = ProbabilityGrid(so.resolution_m, pose[:2], half_m, so.hit_probability,
                                   so.miss_probability, so.min_probability, so.max_probability)
            new = Submap(len(self.submaps), np.array([pose[0], pose[1], 0.0]), grid)
            self.submaps.append(new)
            self.active.append(new)
        ends = transform_points(pose, np.vstack([hits, misses]))
        is_hit = np.r_[np.ones(len(hits), bool), np.zeros(len(misses), bool)]
        into = tuple(self.active)
        for sm in into:
            sm.grid.insert(pose[:2], ends, is_hit)
            sm.node_ids.append(node)
        if self.active[0].grid.n_inserted >= max(2, so.scans_per_submap):
            self.active.pop(0).finish(self.opts.loop_search.levels)
        return into, new

    def add_scan(self, odom_delta: np.ndarray, hits: np.ndarray, misses: np.ndarray,
                 pts: np.ndarray, t_s: float, range_max_m: float, node: int) -> LocalResult:
        """One scan: ``hits``/``misses`` ray ends and ``pts`` matching points (robot frame);
        ``node`` is the id it gets if inserted."""
        from eeslam.geometry import se2_compose

        self.scan_range_m = min(self.opts.range.max_range_m, range_max_m)
        dt = 0.0 if self.last_t_s is None else max(0.0, t_s - self.last_t_s)
        self.last_t_s = t_s
        predicted = se2_compose(self.pose, odom_delta)
        pose, diverged = self.match(predicted, pts, odom_delta, dt)
        self.pose = pose
        if self.similar(pose, t_s):
            return LocalResult(pose, False, pts, (), None, diverged)
        self.last_node_pose = pose
        self.last_node_t_s = t_s
        into, new = self._insert(pose, hits, misses, node)
        return LocalResult(pose, True, pts, into, new, diverged)
