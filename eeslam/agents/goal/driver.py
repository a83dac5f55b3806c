"""The low level of the hierarchical variant (issue #17, item 6): a goal, a global plan, move_base.

The policy's action ``a = (a_dist in [0, 1], a_bearing in [-1, 1])`` (the env's action box, so
the DDPG networks are unchanged) names a point in the robot frame of the pose estimate:
distance ``goal_min_m + a_dist (goal_max_m - goal_min_m)``, bearing ``pi a_bearing``
(:func:`goal_point`). The goal is the cell reachable from the robot on the inflated SLAM
costmap (navfn's ``allow_unknown``: unknown cells at a higher cost) that is nearest to that
point (:func:`snap_goal`); the global plan to it is re-planned every ``replan_period_s`` and
followed by :class:`~baselines.planning.move_base.MoveBase` (the DWA local planner with the
Burger's limits, recoveries, abort), as FD drives. A new goal is asked for after
``decision_steps`` control steps, or earlier when the goal was reached, aborted or unreachable.

The same :class:`GoalDriver` drives the training env (:mod:`eeslam.agents.goal.env`) and the
evaluation policy (:mod:`eeslam.agents.goal.policy`), so both see the same low level.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from baselines.planning.astar import astar, dijkstra, path_from_parents
from baselines.planning.costmap import (
    CostmapConfig,
    cost_grid,
    nearest_cell,
    passable_cell_near,
)
from baselines.planning.dwa import DwaConfig
from baselines.planning.follower import normalise, path_cells_to_xy
from baselines.planning.move_base import MoveBase, MoveBaseConfig
from eeslam.errors import EeslamInputError
from eeslam.geometry import world_to_cell
from eeslam.policy import PolicyInput
from eeslam.slam.options import section_from_mapping
from eeslam.types import GridSpec, Pose2D


@dataclass(frozen=True)
class GoalConfig:
    """The low level's settings (``agent.goal``; docs/ASSUMPTIONS.md, "Hierarchical variant")."""

    decision_steps: int = 10
    """control steps per goal (2 s at 5 Hz) before the policy picks the next one"""
    goal_min_m: float = 0.5
    """distance of the goal point at ``a_dist = 0``"""
    goal_max_m: float = 4.0
    """distance at ``a_dist = 1`` (beyond the 3.5 m lidar range: into what is still unknown)"""
    replan_period_s: float = 1.0
    """global re-planning period to the current goal (FD's ``path_replan_period_s``)"""
    costmap: CostmapConfig = field(default_factory=CostmapConfig)
    move_base: MoveBaseConfig = field(default_factory=MoveBaseConfig)

    def __post_init__(self) -> None:
        if self.decision_steps < 1:
            raise EeslamInputError(None, "agent.goal.decision_steps", "must be >= 1")
        if not 0.0 <= self.goal_min_m <= self.goal_max_m:
            raise EeslamInputError(None, "agent.goal.goal_min_m",
                                   "need 0 <= goal_min_m <= goal_max_m")
        if not self.replan_period_s > 0.0:
            raise EeslamInputError(None, "agent.goal.replan_period_s", "must be > 0")


def goal_config_of(node: dict[str, Any] | None) -> GoalConfig:
    """A :class:`GoalConfig` from the ``agent.goal`` mapping (nested ``costmap``, ``move_base``,
    ``move_base.dwa``); an unknown key is an :class:`EeslamInputError` naming it
    (:func:`~eeslam.slam.options.section_from_mapping`)."""
    data = dict(node or {})
    costmap = section_from_mapping(CostmapConfig, data.pop("costmap", None) or {},
                                   "agent.goal.costmap")
    mb = dict(data.pop("move_base", None) or {})
    dwa = section_from_mapping(DwaConfig, mb.pop("dwa", None) or {}, "agent.goal.move_base.dwa")
    move_base = replace(section_from_mapping(MoveBaseConfig, mb, "agent.goal.move_base"), dwa=dwa)
    return replace(section_from_mapping(GoalConfig, data, "agent.goal"), costmap=costmap,
                   move_base=move_base)


def goal_point(pose: Pose2D, action: np.ndarray, cfg: GoalConfig) -> tuple[float, float]:
    """The map-frame point that ``action`` names from ``pose`` (see module docstring)."""
    a = np.asarray(action, dtype=np.float64).reshape(2)
    dist = cfg.goal_min_m + float(np.clip(a[0], 0.0, 1.0)) * (cfg.goal_max_m - cfg.goal_min_m)
    bearing = pose.yaw_rad + math.pi * float(np.clip(a[1], -1.0, 1.0))
    return pose.x_m + dist * math.cos(bearing), pose.y_m + dist * math.sin(bearing)


def snap_goal(cost: np.ndarray, spec: GridSpec, start: tuple[int, int],
              point_xy: tuple[float, float]) -> tuple[tuple[int, int], np.ndarray] | None:
    """The cell reachable from ``start`` that is nearest to ``point_xy`` and the plan to it
    (``(K, 2)`` cells), or ``None`` when nothing but ``start`` is reachable."""
    dist, parent = dijkstra(cost, start)
    reach = np.isfinite(dist)
    reach[start] = False
    r, c = world_to_cell(spec, np.array([point_xy[0]]), np.array([point_xy[1]]))
    cell = nearest_cell(reach, int(r[0]), int(c[0]))
    if cell is None:
        return None
    return cell, path_from_parents(parent, cell, spec.nx)


class GoalDriver:
    """Drives to the policy's goals (see module docstring); one per robot."""

    def __init__(self, cfg: GoalConfig) -> None:
        self.cfg = cfg
        self.move_base = MoveBase(cfg.move_base)
        self.reset()

    def reset(self) -> None:
        """Forget the goal (a new episode)."""
        self.goal_cell: tuple[int, int] | None = None
        self.goal_xy: tuple[float, float] | None = None
        self.steps_since_goal = 0
        self.status = "none"          # none | active | reached | aborted | unreachable
        self.last_plan_t = -math.inf
        self.n_goals = 0

    def needs_goal(self) -> bool:
        """Whether the policy must pick the next goal before the next control step."""
        return self.status != "active" or self.steps_since_goal >= self.cfg.decision_steps

    def set_goal(self, action: np.ndarray, inp: PolicyInput) -> None:
        """Take the policy's action as the next goal and plan to it."""
        self.n_goals += 1
        self.steps_since_goal = 0
        self.goal_xy = goal_point(inp.pose_est, action, self.cfg)
        spec, cost, xy, start = self._plan_inputs(inp)
        snapped = None if start is None else snap_goal(cost, spec, start, self.goal_xy)
        if snapped is None:
            self.goal_cell, self.status = None, "unreachable"
            return
        self.goal_cell, cells = snapped
        self.status = "active"
        self.last_plan_t = inp.t_s
        self.move_base.set_goal(self._path_xy(spec, xy, cells), 0.0, inp.t_s, xy)

    def _path_xy(self, spec: GridSpec, xy: tuple[float, float], cells: np.ndarray) -> np.ndarray:
        return np.vstack([np.asarray(xy)[None, :], path_cells_to_xy(spec, cells)])

    def _plan_inputs(self, inp: PolicyInput) -> tuple[GridSpec, np.ndarray, tuple[float, float],
                                                     tuple[int, int] | None]:
        """The map's geometry, its inflated costmap, the robot's position and its cell."""
        spec = inp.occupancy.spec
        cost = cost_grid(inp.occupancy.data, spec.resolution_m, self.cfg.costmap)
        xy = (inp.pose_est.x_m, inp.pose_est.y_m)
        return spec, cost, xy, passable_cell_near(cost, spec, xy)

    def _replan(self, inp: PolicyInput) -> None:
        assert self.goal_cell is not None
        spec, cost, xy, start = self._plan_inputs(inp)
        self.last_plan_t = inp.t_s
        cells = np.zeros((0, 2), dtype=np.int64)
        if start is not None:
            cells, _ = astar(cost, start, self.goal_cell)
        if cells.shape[0] == 0:       # the goal fell into a wall the map now shows
            self.status = "unreachable"
            return
        self.move_base.update_path(self._path_xy(spec, xy, cells))

    def command(self, inp: PolicyInput) -> np.ndarray:
        """The normalised action of this control step (turn on the spot when there is no goal)."""
        self.steps_since_goal += 1
        if self.status == "active" and inp.t_s - self.last_plan_t >= self.cfg.replan_period_s:
            self._replan(inp)
        v_now = float(inp.prev_action[0]) * inp.v_max_m_s
        w_now = float(inp.prev_action[1]) * inp.w_max_rad_s
        if self.status != "active":   # stop and turn, within the acceleration window
            dwa = self.cfg.move_base.dwa
            v = max(v_now - dwa.acc_lim_x * inp.dt_s, 0.0)
            w = min(abs(w_now) + dwa.acc_lim_theta * inp.dt_s, 0.5 * inp.w_max_rad_s)
            return normalise(v, w, inp.v_max_m_s, inp.w_max_rad_s)
        step = self.move_base.step(inp.pose_est, v_now, w_now, inp.occupancy.data,
                                   inp.occupancy.spec, inp.t_s, inp.dt_s, inp.scan)
        if step.status != "active":
            self.status = step.status
        return normalise(step.v_m_s, step.w_rad_s, inp.v_max_m_s, inp.w_max_rad_s)

