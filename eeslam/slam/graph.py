"""Cartographer-style 2-D graph SLAM (Hess, Kohler, Rapp, Andor: "Real-Time Loop Closure in 2D
LIDAR SLAM", ICRA 2016).

Local trajectory builder (§IV): the pose is extrapolated with odometry, corrected by real-time
correlative scan matching against the matching submap (branch and bound over a small window),
then refined by nonlinear least squares on the bilinearly smoothed probability grid (Eq. 13);
the scan is inserted into the two active submaps unless Cartographer's motion filter finds it
too close (time, distance, angle) to the last node: then it only updates the tracked pose.

Global optimiser (§V): every trajectory node and every submap is a ``Pose2`` variable; nodes are
tied to the submaps they were inserted into and to the previous node by the local SLAM poses;
every ``loop_search_every_n_nodes``-th node is matched by branch and bound (precomputed max-pooled
grids, Algorithm 3) against the *finished* submaps within ``loop_max_distance_m``, each sampled
at ``loop_sampling_ratio`` and at most ``loop_max_searches_per_node`` of them (if
``loop_shrink_to_fit``, only at poses that keep the scan inside the submap's grid: Cartographer's
``ShrinkToFit``); a match scoring at least ``loop_min_score`` becomes a robust (Huber/Cauchy)
constraint. Cartographer's
global constraint search (``MatchFullSubmap``: the whole submap, every rotation, score at least
``global_localization_min_score``) covers the finished submaps beyond that distance for a
fraction ``global_sampling_ratio`` of the pairs, once ``global_constraint_search_after_n_seconds``
have passed since the last loop closure (:mod:`eeslam.slam.constraint_builder`). The graph is
solved with GTSAM Levenberg–Marquardt every ``optimise_every_n_nodes`` nodes and, if
``min_nodes_between_solves`` > 0, that many nodes after a loop closure; the pose covariance is
the GTSAM marginal of the last solved node plus the local constraints since. The map is rendered
from the submaps at their optimised poses, incrementally (:class:`SubmapRenderer`).
"""

from __future__ import annotations

import logging
import math

import numpy as np

from eeslam.geometry import se2_between, se2_compose, se2_inverse, wrap_angle
from eeslam.slam.base import SlamInput
from eeslam.slam.constraint_builder import FixedRatioSampler, match_full_submap, match_local
from eeslam.slam.pose_graph import PoseGraph, make_noise
from eeslam.slam.probability_grid import ProbabilityGrid
from eeslam.slam.scan_matching import branch_and_bound, precompute_pyramid, refine_pose
from eeslam.slam.scan_points import scan_to_points, transform_points, voxel_filter
from eeslam.slam.submaps import Submap, SubmapRenderer
from eeslam.types import GridSpec, OccupancyGrid, Pose2D

log = logging.getLogger(__name__)

SUBMAP_KEY0 = 1 << 40  #: GTSAM key of submap 0 (node keys are 0, 1, 2, ...)


class GraphSlam:
    """Cartographer-style submap + pose-graph SLAM. All constructor arguments are config values
    (``conf/slam/graph.yaml``); angles in degrees where the name says so."""

    name = "graph"

    def __init__(
        self,
        resolution_m: float = 0.05,
        max_range_m: float = 30.0,
        missing_ray_length_m: float = 5.0,
        scans_per_submap: int = 20,
        voxel_filter_m: float = 0.05,
        loop_voxel_filter_m: float = 0.1,
        hit_probability: float = 0.7,
        miss_probability: float = 0.4,
        min_probability: float = 0.12,
        max_probability: float = 0.97,
        csm_linear_window_m: float = 0.15,
        csm_angular_window_deg: float = 10.0,
        csm_levels: int = 3,
        csm_translation_delta_cost_weight: float = 0.1,
        csm_rotation_delta_cost_weight: float = 0.1,
        refine_occupied_weight: float = 1.0,
        refine_translation_weight: float = 10.0,
        refine_rotation_weight: float = 40.0,
        refine_iterations: int = 15,
        motion_filter_max_time_s: float = 5.0,
        motion_filter_max_distance_m: float = 0.0,
        motion_filter_max_angle_deg: float = 0.0,
        loop_search_every_n_nodes: int = 3,
        loop_sampling_ratio: float = 1.0,
        loop_max_searches_per_node: int = 0,
        loop_max_distance_m: float = 10.0,
        loop_max_distance_range_fraction: float = 0.5,
        loop_linear_window_m: float = 5.0,
        loop_angular_window_deg: float = 30.0,
        loop_window_sigmas: float = 0.0,
        loop_min_linear_window_m: float = 0.3,
        loop_min_angular_window_deg: float = 5.0,
        loop_min_score: float = 0.55,
        loop_min_node_gap: int = 0,
        loop_min_overlap: float = 0.0,
        loop_levels: int = 7,
        loop_shrink_to_fit: bool = False,
        global_sampling_ratio: float = 0.0,
        global_constraint_search_after_n_seconds: float = 10.0,
        global_localization_min_score: float = 0.6,
        optimise_every_n_nodes: int = 30,
        min_nodes_between_solves: int = 5,
        local_sigmas: tuple[float, float, float] = (0.02, 0.02, 0.01),
        loop_sigmas: tuple[float, float, float] = (0.05, 0.05, 0.02),
        robust_loss: str = "huber",
        robust_k: float = 1.345,
        occupied_threshold: float = 0.55,
        free_threshold: float = 0.45,
    ) -> None:
        self.res = float(resolution_m)
        self.max_range_m = float(max_range_m)
        self.missing_ray_m = float(missing_ray_length_m)
        self.scans_per_submap = max(2, int(scans_per_submap))
        self.voxel_m = float(voxel_filter_m)
        self.loop_voxel_m = float(loop_voxel_filter_m)
        self.probs = (hit_probability, miss_probability, min_probability, max_probability)
        self.csm = (float(csm_linear_window_m), math.radians(csm_angular_window_deg),
                    int(csm_levels))
        self.csm_costs = (float(csm_translation_delta_cost_weight),
                          float(csm_rotation_delta_cost_weight))
        self.refine_w = (float(refine_occupied_weight), float(refine_translation_weight),
                         float(refine_rotation_weight), int(refine_iterations))
        self.motion_filter = (float(motion_filter_max_time_s), float(motion_filter_max_distance_m),
                              math.radians(motion_filter_max_angle_deg))
        self.loop_every = max(1, int(loop_search_every_n_nodes))
        self.loop_ratio = float(loop_sampling_ratio)
        self.loop_max_per_node = int(loop_max_searches_per_node)
        self.loop_max_d = float(loop_max_distance_m)
        self.loop_max_d_frac = float(loop_max_distance_range_fraction)
        self.loop_win = (float(loop_linear_window_m), math.radians(loop_angular_window_deg))
        self.loop_win_sigmas = float(loop_window_sigmas)
        self.loop_win_min = (float(loop_min_linear_window_m),
                             math.radians(loop_min_angular_window_deg))
        self.loop_min_score = float(loop_min_score)
        self.loop_min_gap = int(loop_min_node_gap)
        self.loop_min_overlap = float(loop_min_overlap)
        self.loop_levels = int(loop_levels)
        self.loop_shrink = bool(loop_shrink_to_fit)
        self.global_ratio = float(global_sampling_ratio)  # 0: no global search
        self.global_after_s = float(global_constraint_search_after_n_seconds)
        self.global_min_score = float(global_localization_min_score)
        self.opt_every = max(1, int(optimise_every_n_nodes))
        self.min_between = int(min_nodes_between_solves)  # <= 0: loops do not trigger solves
        self.local_sigmas = np.asarray(list(local_sigmas), dtype=np.float64)
        self.loop_noise = make_noise(np.asarray(list(loop_sigmas), dtype=np.float64),
                                     robust=robust_loss, robust_k=robust_k)
        self.thresholds = (float(occupied_threshold), float(free_threshold))
        self.n_loop_closures = 0
        self.n_loop_searches = 0
        self.local_pose = np.zeros(3)
        self.scan_range_m = self.max_range_m
        self.global_from_local = np.zeros(3)
        self.solved_cov = np.zeros((3, 3))
        self.nodes_since_solve = 0

    # ---- lifecycle ------------------------------------------------------------------------
    def reset(self, spec: GridSpec, initial_pose: Pose2D, rng: np.random.Generator) -> None:
        self.spec = spec
        self.rng = rng
        self.local_pose = initial_pose.as_array()
        self.global_from_local = np.zeros(3)
        self.submaps: list[Submap] = []
        self.active: list[Submap] = []
        self.node_local: list[np.ndarray] = []
        self.node_points: list[np.ndarray] = []
        self.node_t: list[float] = []
        self.graph = PoseGraph()
        self.local_noise = make_noise(self.local_sigmas)
        self.last_solve_node = -1
        self.pending_loops = 0
        self.solved_cov = np.diag(self.local_sigmas**2) * 1e-2
        self.nodes_since_solve = 0
        self.track: list[tuple[int, np.ndarray, float]] = []  # (node, pose in node frame, t_s)
        self.renderer = SubmapRenderer(spec, self.thresholds)
        self.solved_submap_max = -1
        self._fin_poses = np.zeros((0, 3))
        self.map_version = 0
        self._occ: tuple[int, OccupancyGrid] | None = None
        self.n_loop_closures = 0
        self.n_loop_searches = 0
        self.n_global_searches = 0
        self.n_global_closures = 0
        self.n_solves = 0
        self.global_sampler = FixedRatioSampler(self.global_ratio)
        self.last_connection_t_s = -math.inf  # latest loop-closure node time (or the first)

    # ---- local SLAM -----------------------------------------------------------------------
    def _match_local(self, predicted: np.ndarray, pts: np.ndarray) -> np.ndarray:
        sm = self.active[0]
        lin, ang, levels = self.csm
        w_occ, w_t, w_r, iters = self.refine_w
        if sm.grid.n_inserted == 0 or pts.shape[0] < 3 or (iters == 0 and lin <= 0 and ang <= 0):
            return predicted
        g = sm.grid
        world = transform_points(predicted, pts)
        margin = lin + (2**levels + 2) * g.resolution_m + np.max(np.abs(pts)) * math.sin(ang)
        prob, origin = g.window(world.min(axis=0) - margin, world.max(axis=0) + margin)
        start = predicted
        if lin > 0 or ang > 0:
            pyr, pad = precompute_pyramid(prob, levels, g.p_min)
            m = branch_and_bound(pyr, pad, origin, g.resolution_m, pts, predicted, lin, ang,
                                 0.0, g.p_min, *self.csm_costs)
            start = predicted if m is None else m.pose
        if iters == 0:
            return start
        # Cartographer: translation prior at the prediction, rotation prior at the CSM result
        prior = np.array([predicted[0], predicted[1], start[2]])
        return refine_pose(prob, origin, g.resolution_m, pts, start, prior,
                           w_occ, w_t, w_r, iters, g.p_min)

    def _insert(self, pose: np.ndarray, hits: np.ndarray, misses: np.ndarray, node: int) -> None:
        if not self.active or self.active[-1].grid.n_inserted >= self.scans_per_submap // 2:
            hp, mp, pmin, pmax = self.probs
            half_m = min(self.max_range_m, self.scan_range_m + 0.5, 10.0)
            grid = ProbabilityGrid(self.res, pose[:2], half_m, hp, mp, pmin, pmax)
            sm = Submap(len(self.submaps), np.array([pose[0], pose[1], 0.0]), grid)
            self.submaps.append(sm)
            self.active.append(sm)
            gpose = se2_compose(self.global_from_local, sm.local_pose)
            self.graph.add_variable(SUBMAP_KEY0 + sm.index, gpose)
        ends = transform_points(pose, np.vstack([hits, misses]))
        is_hit = np.r_[np.ones(len(hits), bool), np.zeros(len(misses), bool)]
        for sm in self.active:
            sm.grid.insert(pose[:2], ends, is_hit)
            sm.node_ids.append(node)
            rel = se2_between(sm.local_pose, pose)
            self.graph.add_between(SUBMAP_KEY0 + sm.index, node, rel, self.local_noise)
        if self.active[0].grid.n_inserted >= self.scans_per_submap:
            done = self.active.pop(0)
            done.finish(self.loop_levels)

    # ---- global SLAM ----------------------------------------------------------------------
    def _search_loops(self, node: int) -> int:
        pts = self._loop_points(node)
        node_g = self.graph.pose(node)
        max_d = min(self.loop_max_d, self.loop_max_d_frac * self.scan_range_m)
        lin_w, ang_w = self._loop_window()
        fin = self._finished_poses()
        dist = np.hypot(fin[:, 0] - node_g[0], fin[:, 1] - node_g[1])
        cands: list[tuple[Submap, np.ndarray]] = []  # in submap (= age) order
        far: list[Submap] = []
        for i in range(len(fin)):
            sm = self.submaps[i]
            if (sm.pyramid is None or node in sm.node_ids
                    or sm.node_ids[-1] > node - self.loop_min_gap):
                continue
            if dist[i] > max_d:
                far.append(sm)
            elif sm.sample(self.loop_ratio):  # Cartographer: distance gate, then the sampler
                cands.append((sm, fin[i]))
        if self.loop_max_per_node > 0:
            # oldest submaps first: recent ones are already tied to the node by the local
            # constraints, the loop-closure information is in the old ones
            cands = cands[:self.loop_max_per_node]
        w_occ, _, _, iters = self.refine_w
        found = 0
        for sm, sm_g in cands:
            guess = se2_compose(sm.local_pose, se2_between(sm_g, node_g))
            if sm.grid.known_fraction(transform_points(guess, pts)) < self.loop_min_overlap:
                continue  # scan mostly outside the submap: matches would slide into it
            self.n_loop_searches += 1
            m = match_local(sm, pts, guess, lin_w, ang_w, self.loop_min_score, w_occ, iters,
                            self.loop_shrink)
            if m is not None:
                self._add_loop(sm, node, m[0])
                found += 1
        self.n_loop_closures += found
        return found + self._search_global(node, pts, far)

    def _loop_points(self, node: int) -> np.ndarray:
        """Loop-closure points: a ``loop_voxel_filter_m`` grid, or the finer local set if
        that leaves fewer than 100."""
        pts = voxel_filter(self.node_points[node], self.loop_voxel_m)
        return pts if pts.shape[0] >= 100 else self.node_points[node]

    def _search_global(self, node: int, pts: np.ndarray, far: list[Submap]) -> int:
        """Cartographer's global constraint search (``MaybeAddGlobalConstraint``), for one
        trajectory: once ``global_constraint_search_after_n_seconds`` have passed since the
        last loop closure, every finished submap beyond the local search distance is matched
        in full (whole submap, all rotations) for a fraction ``global_sampling_ratio`` of the
        (node, submap) pairs (one sampler for the trajectory)."""
        if (self.global_ratio <= 0.0
                or self.node_t[node] - self.last_connection_t_s < self.global_after_s):
            return 0
        w_occ, _, _, iters = self.refine_w
        found = 0
        for sm in far:
            if not self.global_sampler.pulse():
                continue
            self.n_global_searches += 1
            m = match_full_submap(sm, pts, self.global_min_score, w_occ, iters)
            if m is not None:
                self._add_loop(sm, node, m[0])
                found += 1
        self.n_global_closures += found
        return found

    def _add_loop(self, sm: Submap, node: int, pose_in_submap: np.ndarray) -> None:
        rel = se2_between(sm.local_pose, pose_in_submap)
        self.graph.add_between(SUBMAP_KEY0 + sm.index, node, rel, self.loop_noise)
        self.last_connection_t_s = max(self.last_connection_t_s, self.node_t[node])

    def _finished_poses(self) -> np.ndarray:
        """Global poses ``(k, 3)`` of the finished submaps (``submaps[:k]``: they finish in
        order), cached until the next solve."""
        k = len(self._fin_poses)
        while k < len(self.submaps) and self.submaps[k].finished:
            k += 1
        if k > len(self._fin_poses):
            new = [self.graph.pose(SUBMAP_KEY0 + i) for i in range(len(self._fin_poses), k)]
            self._fin_poses = np.vstack([self._fin_poses, np.array(new)])
        return self._fin_poses

    def _loop_window(self) -> tuple[float, float]:
        """Search window: ``loop_window_sigmas`` standard deviations of the current pose
        (an upper bound of the node-submap uncertainty), clipped to the configured min/max;
        ``loop_window_sigmas = 0`` keeps the fixed maximum window (Cartographer's)."""
        if self.loop_win_sigmas <= 0:
            return self.loop_win
        cov = self.covariance
        sig_xy = math.sqrt(max(float(np.linalg.eigvalsh(cov[:2, :2]).max()), 0.0))
        sig_th = math.sqrt(max(float(cov[2, 2]), 0.0))
        lin = min(max(self.loop_win_sigmas * sig_xy, self.loop_win_min[0]), self.loop_win[0])
        ang = min(max(self.loop_win_sigmas * sig_th, self.loop_win_min[1]), self.loop_win[1])
        return lin, ang

    def _solve(self) -> None:
        self.graph.optimise()
        last = len(self.node_local) - 1
        self.global_from_local = se2_compose(self.graph.pose(last),
                                             se2_inverse(self.node_local[last]))
        self.solved_cov = self.graph.marginal(last)
        self.last_solve_node = last
        self.pending_loops = 0
        self.nodes_since_solve = 0
        self.n_solves += 1
        self.solved_submap_max = max((sm.index for sm in self.submaps
                                      if sm.node_ids and sm.node_ids[0] <= last), default=-1)
        self.renderer.invalidate()  # every submap may have moved
        self._fin_poses = np.zeros((0, 3))
        self.map_version += 1

    def _similar(self, pose: np.ndarray, t_s: float) -> bool:
        """Cartographer's ``MotionFilter::IsSimilar`` against the last node (local frame); off
        when both the distance and the angle threshold are 0 (the constructor default)."""
        max_t, max_d, max_a = self.motion_filter
        if not self.node_local or (max_d <= 0.0 and max_a <= 0.0):
            return False
        last = self.node_local[-1]
        return (t_s - self.node_t[-1] <= max_t
                and math.hypot(pose[0] - last[0], pose[1] - last[1]) <= max_d
                and abs(float(wrap_angle(pose[2] - last[2]))) <= max_a)

    def update(self, inp: SlamInput) -> None:
        predicted = se2_compose(self.local_pose, inp.odom_delta.as_array())
        hits, misses = scan_to_points(inp.scan, self.max_range_m, self.missing_ray_m)
        self.scan_range_m = min(self.max_range_m, inp.scan.range_max_m)
        pts = voxel_filter(hits, self.voxel_m)
        pose = self._match_local(predicted, pts) if self.active else predicted
        self.local_pose = pose
        if self._similar(pose, float(inp.t_s)):
            # tracked but not inserted: no node, no submap update (Cartographer semantics)
            ref = len(self.node_local) - 1
            self.track.append((ref, se2_between(self.node_local[ref], pose), float(inp.t_s)))
            return
        node = len(self.node_local)
        self.track.append((node, np.zeros(3), float(inp.t_s)))
        self.node_local.append(pose)
        self.node_points.append(pts)
        self.node_t.append(float(inp.t_s))
        self.graph.add_variable(node, se2_compose(self.global_from_local, pose))
        if node == 0:
            self.last_connection_t_s = float(inp.t_s)  # the global search gate counts from here
            self.graph.add_prior(0, se2_compose(self.global_from_local, pose),
                                 np.array([1e-4, 1e-4, 1e-5]))
        else:
            rel = se2_between(self.node_local[node - 1], pose)
            self.graph.add_between(node - 1, node, rel, self.local_noise)
        self._insert(pose, hits, misses, node)
        self.map_version += 1
        self.nodes_since_solve += 1
        if node % self.loop_every == 0 and pts.shape[0] >= 3:
            self.pending_loops += self._search_loops(node)
        if (self.nodes_since_solve >= self.opt_every
                or (self.pending_loops and 0 < self.min_between <= self.nodes_since_solve)):
            self._solve()

    # ---- outputs --------------------------------------------------------------------------
    def finalize(self) -> None:
        """Solve the graph with every constraint so far (the end-of-run global optimisation)."""
        if self.node_local and self.last_solve_node != len(self.node_local) - 1:
            self._solve()

    @property
    def pose(self) -> Pose2D:
        return Pose2D.from_array(se2_compose(self.global_from_local, self.local_pose))

    @property
    def covariance(self) -> np.ndarray:
        """Marginal of the last solved node plus ``local_sigmas²`` per node since (3×3)."""
        grow = np.diag(self.local_sigmas**2) * self.nodes_since_solve
        return np.asarray(self.solved_cov + grow, dtype=np.float64)

    def _node_global(self) -> np.ndarray:
        out = np.empty((len(self.node_local), 3))
        for i, p in enumerate(self.node_local):
            if i <= self.last_solve_node:
                out[i] = self.graph.pose(i)
            else:
                out[i] = se2_compose(self.global_from_local, p)
        return out

    def trajectory(self) -> np.ndarray:
        """One row per update: its node's optimised pose composed with the tracked offset."""
        if not self.track:
            return np.zeros((0, 4))
        nodes = self._node_global()
        ref = np.array([t[0] for t in self.track])
        rel = np.array([t[1] for t in self.track])
        base = nodes[ref]
        c, s = np.cos(base[:, 2]), np.sin(base[:, 2])
        out = np.empty((len(self.track), 4))
        out[:, 0] = [t[2] for t in self.track]
        out[:, 1] = base[:, 0] + c * rel[:, 0] - s * rel[:, 1]
        out[:, 2] = base[:, 1] + s * rel[:, 0] + c * rel[:, 1]
        out[:, 3] = wrap_angle(base[:, 2] + rel[:, 2])
        return out

    def _submap_global(self, sm: Submap) -> np.ndarray:
        if sm.index <= self.solved_submap_max:
            return self.graph.pose(SUBMAP_KEY0 + sm.index)
        return se2_compose(self.global_from_local, sm.local_pose)

    def occupancy(self) -> OccupancyGrid:
        """The submaps rendered at their current poses; cached until a node is inserted or the
        graph is solved (finished submaps are re-rendered only after a solve)."""
        if self._occ is not None and self._occ[0] == self.map_version:
            return self._occ[1]
        done = [s for s in self.submaps if s.finished]
        data = self.renderer.render(done, self.active, self._submap_global)
        data.flags.writeable = False  # shared by every caller until the map changes
        occ = OccupancyGrid(data, self.spec)
        self._occ = (self.map_version, occ)
        return occ
