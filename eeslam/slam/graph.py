"""Cartographer-style 2-D graph SLAM (Hess, Kohler, Rapp, Andor: "Real-Time Loop Closure in 2D
LIDAR SLAM", ICRA 2016).

Local trajectory builder (§IV): :class:`eeslam.slam.local_slam.LocalSlam` (odometry
extrapolation, motion-scaled real-time correlative matching on a smeared grid, refinement with a
time-weighted odometry prior, divergence check, motion filter, submap insertion). Settings: one
frozen record per component (:mod:`eeslam.slam.graph_options`); the option names below are
``section.key`` of ``conf/slam/graph.yaml``.

Global optimiser (§V): every trajectory node and every submap is a ``Pose2`` variable; nodes are
tied to the submaps they were inserted into and to the previous node by the local SLAM poses;
every ``loop_search.every_n_nodes``-th node is matched by branch and bound (max-pooled grids
precomputed once per finished submap, Algorithm 3) against the *finished* submaps within
``loop_search.max_distance_m``, each sampled at ``loop_search.sampling_ratio`` and at most
``loop_search.max_searches_per_node`` of them, in a window of ``loop_search.window_sigmas``
pose standard deviations (:meth:`GraphSlam._loop_window`; with ``loop_search.shrink_to_fit``
only at poses that keep the scan inside the submap's grid: Cartographer's ``ShrinkToFit``); with
``loop_search.retry_after_m`` > 0 a submap whose search failed is not searched again until the
node estimate has moved that far or the graph was solved. A match scoring at least
``loop_search.min_score`` becomes a robust (Huber/Cauchy) constraint. Cartographer's global
constraint search (``MatchFullSubmap``: the whole submap, every rotation, score at least
``global_search.min_score``) covers the finished submaps beyond that distance for a fraction
``global_search.sampling_ratio`` of the pairs, once ``global_search.after_n_seconds`` have
passed since the last loop closure (:mod:`eeslam.slam.constraint_builder`). The graph is solved
with GTSAM Levenberg–Marquardt every ``solver.optimise_every_n_nodes`` nodes and, if
``solver.min_nodes_between_solves`` > 0, that many nodes after a loop closure; the pose
covariance is the GTSAM marginal of the last solved node plus the local constraints since. The
map is rendered from the submaps at their optimised poses, incrementally
(:class:`SubmapRenderer`).
"""

from __future__ import annotations

import logging
import math
from typing import Any

import numpy as np

from eeslam.geometry import se2_between, se2_compose, se2_inverse, wrap_angle
from eeslam.slam.base import SlamInput
from eeslam.slam.constraint_builder import FixedRatioSampler, match_full_submap, match_local
from eeslam.slam.graph_options import GraphSlamOptions
from eeslam.slam.local_slam import LocalSlam
from eeslam.slam.options import merge_sections
from eeslam.slam.pose_graph import PoseGraph, make_noise
from eeslam.slam.scan_points import scan_to_points, transform_points, voxel_filter
from eeslam.slam.submaps import Submap, SubmapRenderer
from eeslam.types import GridSpec, OccupancyGrid, Pose2D

log = logging.getLogger(__name__)

SUBMAP_KEY0 = 1 << 40  #: GTSAM key of submap 0 (node keys are 0, 1, 2, ...)


class GraphSlam:
    """Cartographer-style submap + pose-graph SLAM: a :class:`LocalSlam` plus the pose graph
    and its loop-closure searches. Configured by one :class:`GraphSlamOptions` (or its nested
    sections as keyword mappings, as ``conf/slam/graph.yaml`` holds them)."""

    name = "graph"

    def __init__(self, options: GraphSlamOptions | None = None, **sections: Any) -> None:
        # keyword sections override ``options`` key by key
        self.opts = merge_sections(GraphSlamOptions, options, sections)
        o = self.opts
        self.res = o.submaps.resolution_m
        self.local_sigmas = np.asarray(o.solver.local_sigmas, dtype=np.float64)
        self.loop_noise = make_noise(np.asarray(o.solver.loop_sigmas, dtype=np.float64),
                                     robust=o.solver.robust_loss, robust_k=o.solver.robust_k)
        self.n_loop_closures = 0
        self.n_loop_searches = 0
        self.local = LocalSlam(o)
        self.global_from_local = np.zeros(3)
        self.solved_cov = np.zeros((3, 3))
        self.nodes_since_solve = 0

    # ---- lifecycle ------------------------------------------------------------------------
    def reset(self, spec: GridSpec, initial_pose: Pose2D, rng: np.random.Generator) -> None:
        self.spec = spec
        self.rng = rng
        self.local.reset(initial_pose.as_array())
        self.global_from_local = np.zeros(3)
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
        self.renderer = SubmapRenderer(spec, (self.opts.output.occupied_threshold,
                                              self.opts.output.free_threshold))
        self.solved_submap_max = -1
        self._fin_poses = np.zeros((0, 3))
        self.map_version = 0
        self._occ: tuple[int, OccupancyGrid] | None = None
        self.n_loop_closures = 0
        self.n_loop_searches = 0
        self.n_loop_skipped = 0
        self.n_global_searches = 0
        self.n_global_closures = 0
        self.n_solves = 0
        self.global_sampler = FixedRatioSampler(self.opts.global_search.sampling_ratio)
        self.last_connection_t_s = -math.inf  # latest loop-closure node time (or the first)
        self._failed: dict[int, tuple[np.ndarray, int]] = {}  # submap -> (node pose, n_solves)

    @property
    def submaps(self) -> list[Submap]:
        return self.local.submaps

    @property
    def active(self) -> list[Submap]:
        return self.local.active

    @property
    def local_pose(self) -> np.ndarray:
        return self.local.pose

    @property
    def n_diverged(self) -> int:
        return self.local.n_diverged

    # ---- global SLAM ----------------------------------------------------------------------
    def _search_loops(self, node: int) -> int:
        ls = self.opts.loop_search
        pts = self._loop_points(node)
        node_g = self.graph.pose(node)
        max_d = min(ls.max_distance_m, ls.max_distance_range_fraction * self.local.scan_range_m)
        lin_w, ang_w = self._loop_window()
        fin = self._finished_poses()
        dist = np.hypot(fin[:, 0] - node_g[0], fin[:, 1] - node_g[1])
        cands: list[tuple[Submap, np.ndarray]] = []  # in submap (= age) order
        far: list[Submap] = []
        for i in range(len(fin)):
            sm = self.submaps[i]
            if (sm.pyramid is None or node in sm.node_ids
                    or sm.node_ids[-1] > node - ls.min_node_gap):
                continue
            if dist[i] > max_d:
                far.append(sm)
            elif self._may_succeed(sm, node_g) and sm.sample(ls.sampling_ratio):
                cands.append((sm, fin[i]))  # Cartographer: distance gate, then the sampler
        if ls.max_searches_per_node > 0:
            # oldest submaps first: recent ones are already tied to the node by the local
            # constraints, the loop-closure information is in the old ones
            cands = cands[:ls.max_searches_per_node]
        w_occ, iters = self.opts.refinement.occupied_space_weight, self.opts.refinement.iterations
        found = 0
        for sm, sm_g in cands:
            guess = se2_compose(sm.local_pose, se2_between(sm_g, node_g))
            if sm.grid.known_fraction(transform_points(guess, pts)) < ls.min_overlap:
                continue  # scan mostly outside the submap: matches would slide into it
            self.n_loop_searches += 1
            m = match_local(sm, pts, guess, lin_w, ang_w, ls.min_score, w_occ, iters,
                            ls.shrink_to_fit, ls.refine_unknown_probability)
            if m is not None:
                self._add_loop(sm, node, m[0])
                self._failed.pop(sm.index, None)
                found += 1
            else:
                self._failed[sm.index] = (node_g, self.n_solves)
        self.n_loop_closures += found
        return found + self._search_global(node, pts, far)

    def _may_succeed(self, sm: Submap, node_g: np.ndarray) -> bool:
        """Search scheduling: after a failed search of ``sm`` skip it until the node estimate
        has moved ``loop_search.retry_after_m`` from the failed one or the graph was solved
        (the same window around nearly the same guess cannot succeed); 0: always search."""
        retry = self.opts.loop_search.retry_after_m
        last = self._failed.get(sm.index)
        if retry <= 0 or last is None or last[1] != self.n_solves:
            return True
        if math.hypot(node_g[0] - last[0][0], node_g[1] - last[0][1]) >= retry:
            return True
        self.n_loop_skipped += 1
        return False

    def _loop_points(self, node: int) -> np.ndarray:
        """Loop-closure points: a ``loop_search.voxel_filter_m`` grid, or the finer local set
        if that leaves fewer than 100."""
        ls = self.opts.loop_search
        src = self.node_points[node]
        if ls.max_point_range_m > 0:
            src = src[np.hypot(src[:, 0], src[:, 1]) <= ls.max_point_range_m]
        pts = voxel_filter(src, ls.voxel_filter_m)
        return pts if pts.shape[0] >= 100 else src

    def _search_global(self, node: int, pts: np.ndarray, far: list[Submap]) -> int:
        """Cartographer's global constraint search (``MaybeAddGlobalConstraint``), for one
        trajectory: once ``global_constraint_search_after_n_seconds`` have passed since the
        last loop closure, every finished submap beyond the local search distance is matched
        in full (whole submap, all rotations) for a fraction ``global_sampling_ratio`` of the
        (node, submap) pairs (one sampler for the trajectory)."""
        gs = self.opts.global_search
        if (gs.sampling_ratio <= 0.0
                or self.node_t[node] - self.last_connection_t_s < gs.after_n_seconds):
            return 0
        w_occ, iters = self.opts.refinement.occupied_space_weight, self.opts.refinement.iterations
        found = 0
        for sm in far:
            if not self.global_sampler.pulse():
                continue
            self.n_global_searches += 1
            m = match_full_submap(sm, pts, gs.min_score, w_occ, iters)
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
        ls = self.opts.loop_search
        lin_max, ang_max = ls.linear_search_window_m, math.radians(ls.angular_search_window_deg)
        if ls.window_sigmas <= 0:
            return lin_max, ang_max
        cov = self.covariance
        sig_xy = math.sqrt(max(float(np.linalg.eigvalsh(cov[:2, :2]).max()), 0.0))
        sig_th = math.sqrt(max(float(cov[2, 2]), 0.0))
        lin = min(max(ls.window_sigmas * sig_xy, ls.min_linear_window_m), lin_max)
        ang = min(max(ls.window_sigmas * sig_th, math.radians(ls.min_angular_window_deg)),
                  ang_max)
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

    def update(self, inp: SlamInput) -> None:
        o = self.opts
        hits, misses = scan_to_points(inp.scan, o.range.max_range_m, o.range.missing_ray_length_m)
        pts = voxel_filter(hits, o.range.voxel_filter_m)
        t_s = float(inp.t_s)
        node = len(self.node_local)
        res = self.local.add_scan(inp.odom_delta.as_array(), hits, misses, pts, t_s,
                                  inp.scan.range_max_m, node)
        pose = res.pose
        if not res.inserted:
            # tracked but not inserted: no node, no submap update (Cartographer semantics)
            ref = len(self.node_local) - 1
            self.track.append((ref, se2_between(self.node_local[ref], pose), t_s))
            return
        self.track.append((node, np.zeros(3), t_s))
        self.node_local.append(pose)
        self.node_points.append(pts)
        self.node_t.append(t_s)
        self.graph.add_variable(node, se2_compose(self.global_from_local, pose))
        if node == 0:
            self.last_connection_t_s = t_s  # the global search gate counts from here
            self.graph.add_prior(0, se2_compose(self.global_from_local, pose),
                                 np.array([1e-4, 1e-4, 1e-5]))
        else:
            rel = se2_between(self.node_local[node - 1], pose)
            self.graph.add_between(node - 1, node, rel, self.local_noise)
        if res.new_submap is not None:
            sm = res.new_submap
            self.graph.add_variable(SUBMAP_KEY0 + sm.index,
                                    se2_compose(self.global_from_local, sm.local_pose))
        for sm in res.submaps:
            self.graph.add_between(SUBMAP_KEY0 + sm.index, node,
                                   se2_between(sm.local_pose, pose), self.local_noise)
        self.map_version += 1
        self.nodes_since_solve += 1
        if node % max(1, o.loop_search.every_n_nodes) == 0 and pts.shape[0] >= 3:
            self.pending_loops += self._search_loops(node)
        between = o.solver.min_nodes_between_solves
        if (self.nodes_since_solve >= max(1, o.solver.optimise_every_n_nodes)
                or (self.pending_loops and 0 < between <= self.nodes_since_solve)):
            self._solve()

    # ---- outputs --------------------------------------------------------------------------
    def finalize(self) -> None:
        """Solve the graph with every constraint so far (the end-of-run global optimisation)."""
        if self.node_local and self.last_solve_node != len(self.node_local) - 1:
            self._solve()

    @property
    def pose(self) -> Pose2D:
        return Pose2D.from_array(se2_compose(self.global_from_local, self.local.pose))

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
