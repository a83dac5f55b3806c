"""FD — explore_lite + move_base (the paper's baseline [19]), TurtleBot3 Burger configuration.

Loop (explore_lite ``explore.cpp`` ``makePlan`` + :class:`baselines.planning.move_base.MoveBase`):

1. every ``1 / planner_frequency_hz`` seconds (and when the goal is reached or unreachable)
   search frontiers on the SLAM map (:func:`baselines.planning.frontier.find_frontiers`) and take
   the cheapest one that is not blacklisted and has an A* path on the map inflated by the robot
   radius;
2. if the same goal has made no progress (its distance did not shrink) for
   ``progress_timeout_s`` it is blacklisted (explore_lite's ``progress_timeout``); a goal
   that has no path, or that was reached while its frontier persists, is blacklisted too;
3. the global plan (Dijkstra/A* on the SLAM map inflated as costmap_2d, navfn's
   ``allow_unknown``) is re-planned every ``path_replan_period_s`` and followed by move_base: the
   DWA local planner with the Burger's limits, stop-and-rotate to the goal yaw (explore_lite
   sends yaw 0), rotate recoveries when oscillating or stuck, abort (then blacklist) when they
   are exhausted;
4. when no reachable frontier remains the policy returns ``stop_reason="no_frontier"``.

Only the SLAM outputs in :class:`~eeslam.policy.PolicyInput` are used, never the world's ground
truth.
"""

from __future__ import annotations

import logging
from typing import Any

import numpy as np

from baselines.planning.astar import dijkstra, path_from_parents
from baselines.planning.costmap import (
    CostmapConfig,
    cost_grid,
    known_free,
    nearest_cell,
    passable_cell_near,
)
from baselines.planning.dwa import DwaConfig
from baselines.planning.follower import normalise, path_cells_to_xy
from baselines.planning.frontier import Frontier, find_frontiers
from baselines.planning.move_base import MoveBase, MoveBaseConfig
from eeslam.geometry import world_to_cell
from eeslam.policy import Decision, PolicyInput
from eeslam.types import GridSpec
from eeslam.world.base import World

log = logging.getLogger(__name__)


class FrontierExplorer:
    """explore_lite-style frontier exploration (a :class:`~eeslam.policy.Policy`).

    Parameters are explore_lite's launch-file values and TurtleBot3's move_base files unless
    noted (docs/ASSUMPTIONS.md, "FD = explore_lite + move_base").
    """

    name = "frontier"

    def __init__(
        self,
        potential_scale: float = 3.0,
        gain_scale: float = 1.0,
        min_frontier_size_m: float = 0.75,
        planner_frequency_hz: float = 0.33,
        path_replan_period_s: float = 1.0,
        progress_timeout_s: float = 30.0,
        blacklist_radius_m: float = 0.25,
        goal_snap_m: float = 0.5,
        initial_spin_s: float = 12.0,
        goal_yaw_rad: float = 0.0,
        costmap: dict[str, Any] | None = None,
        move_base: dict[str, Any] | None = None,
        dwa: dict[str, Any] | None = None,
    ) -> None:
        self.potential_scale = float(potential_scale)
        self.gain_scale = float(gain_scale)
        self.min_frontier_size_m = float(min_frontier_size_m)
        self.planner_period_s = 1.0 / max(float(planner_frequency_hz), 1e-6)
        self.path_replan_period_s = float(path_replan_period_s)
        self.progress_timeout_s = float(progress_timeout_s)
        self.blacklist_radius_m = float(blacklist_radius_m)
        self.goal_snap_m = float(goal_snap_m)
        self.initial_spin_s = float(initial_spin_s)
        self.goal_yaw_rad = float(goal_yaw_rad)
        self.costmap_cfg = CostmapConfig(**dict(costmap or {}))
        self.move_base_cfg = MoveBaseConfig(**dict(move_base or {}),
                                            dwa=DwaConfig(**dict(dwa or {})))
        self._clear()

    def _clear(self) -> None:
        self.blacklist: list[tuple[float, float]] = []
        self.goal_xy: tuple[float, float] | None = None
        self.path_xy: np.ndarray | None = None
        self.move_base = MoveBase(self.move_base_cfg)
        self.t_s = 0.0
        self.last_select_t = -np.inf
        self.last_path_t = -np.inf
        self.last_progress_t = 0.0
        self.prev_distance_m = np.inf
        self.spin_t = 0.0
        self.n_goals = 0

    def reset(self, world: World, rng: np.random.Generator) -> None:
        """Forget the previous episode (the world's ground truth is not used)."""
        del world, rng
        self._clear()

    # -- goal selection ------------------------------------------------------------------------
    def _blacklisted(self, xy: tuple[float, float]) -> bool:
        return any(
            np.hypot(xy[0] - b[0], xy[1] - b[1]) <= self.blacklist_radius_m for b in self.blacklist
        )

    def _goal_cell(
        self, f: Frontier, spec: GridSpec, reach_dist: np.ndarray
    ) -> tuple[int, int] | None:
        """Reachable cell nearest to the frontier's centroid, within ``goal_snap_m`` of it."""
        r, c = world_to_cell(spec, np.array([f.centroid_xy_m[0]]), np.array([f.centroid_xy_m[1]]))
        rows, cols = f.cells[:, 0], f.cells[:, 1]
        k = int(np.argmin((rows - r[0]) ** 2 + (cols - c[0]) ** 2))
        r0, c0 = int(rows[k]), int(cols[k])
        snap = max(int(np.ceil(self.goal_snap_m / spec.resolution_m)), 1)
        lo_r, hi_r = max(r0 - snap, 0), min(r0 + snap + 1, spec.ny)
        lo_c, hi_c = max(c0 - snap, 0), min(c0 + snap + 1, spec.nx)
        win = np.isfinite(reach_dist[lo_r:hi_r, lo_c:hi_c])
        cell = nearest_cell(win, r0 - lo_r, c0 - lo_c)
        if cell is None:
            return None
        rr, cc = cell[0] + lo_r, cell[1] + lo_c
        if (rr - r0) ** 2 + (cc - c0) ** 2 > snap**2:
            return None
        return rr, cc

    def _select_goal(self, inp: PolicyInput) -> bool:
        """Pick the cheapest reachable, non-blacklisted frontier; ``False`` when none is left."""
        occ = inp.occupancy.data
        spec = inp.occupancy.spec
        xy = (inp.pose_est.x_m, inp.pose_est.y_m)
        frontiers = find_frontiers(
            occ,
            spec,
            xy,
            self.potential_scale,
            self.gain_scale,
            self.min_frontier_size_m,
        )
        cost = cost_grid(occ, spec.resolution_m, self.costmap_cfg)
        start = passable_cell_near(cost, spec, xy)
        if start is None:
            return False
        dist, parent = dijkstra(cost, start)
        for f in frontiers:
            cell = self._goal_cell(f, spec, dist)
            if cell is None:
                if not self._blacklisted(f.centroid_xy_m):
                    self.blacklist.append(f.centroid_xy_m)  # move_base would abort: no path
                continue
            goal_xy = path_cells_to_xy(spec, np.array([cell]))[0]
            if self._blacklisted(f.centroid_xy_m):
                continue
            same = self.goal_xy is not None and (
                np.hypot(f.centroid_xy_m[0] - self.goal_xy[0], f.centroid_xy_m[1] - self.goal_xy[1])
                <= self.blacklist_radius_m
            )
            if not same or f.min_distance_m < self.prev_distance_m:
                self.last_progress_t = inp.t_s
                self.prev_distance_m = f.min_distance_m
            if same and inp.t_s - self.last_progress_t > self.progress_timeout_s:
                log.debug("blacklisting %s after no progress", f.centroid_xy_m)
                self.blacklist.append(f.centroid_xy_m)
                continue
            if not same:
                self.n_goals += 1
            self.goal_xy = f.centroid_xy_m
            self._set_path(path_from_parents(parent, cell, spec.nx), spec, xy, goal_xy,
                           new_goal=not same)
            self.last_select_t = inp.t_s
            self.last_path_t = inp.t_s
            return True
        return False

    def _set_path(
        self, cells: np.ndarray, spec: GridSpec, xy: tuple[float, float], goal_xy: np.ndarray,
        new_goal: bool = False,
    ) -> None:
        pts = path_cells_to_xy(spec, cells) if cells.shape[0] else np.zeros((0, 2))
        was_none = self.path_xy is None
        self.path_xy = np.vstack([np.asarray(xy)[None, :], pts, goal_xy[None, :]])
        if new_goal or was_none:
            self.move_base.set_goal(self.path_xy, self.goal_yaw_rad, self.t_s, xy)
        else:
            self.move_base.update_path(self.path_xy)

    def _replan_path(self, inp: PolicyInput) -> bool:
        """Re-plan to the current goal on the current map; ``False`` when it became unreachable."""
        assert self.path_xy is not None
        occ = inp.occupancy.data
        spec = inp.occupancy.spec
        xy = (inp.pose_est.x_m, inp.pose_est.y_m)
        cost = cost_grid(occ, spec.resolution_m, self.costmap_cfg)
        start = passable_cell_near(cost, spec, xy)
        if start is None:
            return False
        dist, parent = dijkstra(cost, start)
        goal_xy = self.path_xy[-1]
        gr, gc = world_to_cell(spec, np.array([goal_xy[0]]), np.array([goal_xy[1]]))
        cell = nearest_cell(np.isfinite(dist), int(gr[0]), int(gc[0]))
        if cell is None:
            return False
        snap = self.goal_snap_m / spec.resolution_m
        if np.hypot(cell[0] - gr[0], cell[1] - gc[0]) > snap:
            return False
        self._set_path(path_from_parents(parent, cell, spec.nx), spec, xy, goal_xy)
        self.last_path_t = inp.t_s
        return True

    # -- control ---------------------------------------------------------------------------------
    def act(self, inp: PolicyInput) -> Decision:
        """One control step: (re)select a frontier, (re)plan, follow the path."""
        occ = inp.occupancy.data
        self.t_s = inp.t_s
        if not known_free(occ).any():
            return self._spin(inp)
        due = inp.t_s - self.last_select_t >= self.planner_period_s
        if self.path_xy is None or due:
            if not self._select_goal(inp):
                return self._stop()
        elif inp.t_s - self.last_path_t >= self.path_replan_period_s and not self._replan_path(inp):
            self._blacklist_goal()
            if not self._select_goal(inp):
                return self._stop()
        assert self.path_xy is not None
        v_now = float(inp.prev_action[0]) * inp.v_max_m_s
        w_now = float(inp.prev_action[1]) * inp.w_max_rad_s
        step = self.move_base.step(inp.pose_est, v_now, w_now, occ, inp.occupancy.spec,
                                   inp.t_s, inp.dt_s, inp.scan)
        if step.status != "active":
            # reached while its frontier persists, or aborted by move_base: never return to it
            self._blacklist_goal()
            self.path_xy = None
            self.last_select_t = -np.inf
        return Decision(normalise(step.v_m_s, step.w_rad_s, inp.v_max_m_s, inp.w_max_rad_s))

    def _blacklist_goal(self) -> None:
        if self.goal_xy is not None and not self._blacklisted(self.goal_xy):
            self.blacklist.append(self.goal_xy)

    def _spin(self, inp: PolicyInput) -> Decision:
        """No free cell known yet: turn on the spot (bounded), then give up."""
        self.spin_t += inp.dt_s
        if self.spin_t > self.initial_spin_s:
            return self._stop()
        return Decision(np.array([0.0, 0.5], dtype=np.float32))

    def _stop(self) -> Decision:
        return Decision(np.zeros(2, dtype=np.float32), stop_reason="no_frontier")
