"""A ``move_base`` stand-in: DWA path following, goal tolerance, oscillation and recoveries.

State machine of ROS ``move_base`` (``move_base.cpp``) with the TurtleBot3 ``move_base_params``:

* **CONTROLLING**: the global plan (from the caller's planner on the inflated costmap) is
  followed by :func:`baselines.planning.dwa.dwa_command` on the local costmap of the current
  scan (or of the SLAM map when no scan is given). Within ``xy_goal_tolerance_m`` of the
  goal the robot stops and turns in place to the goal yaw (DWA's latched stop-and-rotate); within
  ``yaw_goal_tolerance_rad`` the goal is *reached*.
* **Oscillation / no valid command**: if the robot has not moved ``oscillation_distance_m`` for
  ``oscillation_timeout_s``, or DWA found no valid trajectory for ``controller_patience_s``,
  move_base runs its next recovery behaviour (conservative reset, rotate, aggressive reset,
  rotate: the costmap resets are no-ops on a SLAM map, so the recoveries are in-place 360-degree
  rotations at ``recovery_yaw_rate_rad_s``, rotate_recovery's ``max_rotational_vel``).
* **ABORTED**: after ``max_recoveries`` recoveries on one goal (move_base's list is exhausted),
  the goal is aborted (explore_lite then blacklists it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from baselines.planning.dwa import (
    DwaConfig,
    dwa_command,
    local_map,
    rotate_command,
    scan_local_map,
)
from baselines.planning.follower import advance_progress
from eeslam.geometry import wrap_angle
from eeslam.types import GridSpec, Pose2D, Scan


@dataclass(frozen=True)
class MoveBaseConfig:
    """move_base parameters (TurtleBot3 ``move_base_params.yaml`` unless noted)."""

    controller_patience_s: float = 15.0
    oscillation_timeout_s: float = 10.0
    oscillation_distance_m: float = 0.2
    max_recoveries: int = 2               # the two rotate recoveries of move_base's default list
    recovery_yaw_rate_rad_s: float = 1.0  # rotate_recovery max_rotational_vel
    rotate_to_goal_yaw: bool = True       # explore_lite sends goals with yaw 0 (orientation w=1)
    search_window: int = 12               # path points searched ahead for the progress index
    dwa: DwaConfig = field(default_factory=DwaConfig)


@dataclass(frozen=True)
class MoveBaseStep:
    """One command (SI) and the goal status: ``"active"``, ``"reached"`` or ``"aborted"``."""

    v_m_s: float
    w_rad_s: float
    status: str
    mode: str


class MoveBase:
    """Drives to one goal at a time along a global plan (see module docstring)."""

    def __init__(self, cfg: MoveBaseConfig) -> None:
        self.cfg = cfg
        self.path_xy: np.ndarray = np.zeros((0, 2))
        self.goal_yaw = 0.0
        self._new_goal(0.0, (0.0, 0.0))

    def _new_goal(self, t_s: float, xy: tuple[float, float]) -> None:
        self.progress = 0
        self.mode = "controlling"
        self.last_valid_t = t_s
        self.osc_t = t_s
        self.osc_xy = xy
        self.n_recoveries = 0
        self.recovery_left_rad = 0.0

    def set_goal(self, path_xy_m: np.ndarray, goal_yaw_rad: float, t_s: float,
                 xy: tuple[float, float]) -> None:
        """A new goal: its global plan ``(K, 2)`` (robot first, goal last)."""
        self.path_xy = np.asarray(path_xy_m, dtype=np.float64)
        self.goal_yaw = float(goal_yaw_rad)
        self._new_goal(t_s, xy)

    def update_path(self, path_xy_m: np.ndarray) -> None:
        """A re-planned global plan to the same goal (move_base's planner thread)."""
        self.path_xy = np.asarray(path_xy_m, dtype=np.float64)
        self.progress = 0

    def step(self, pose: Pose2D, v_now: float, w_now: float, occupancy: np.ndarray,
             spec: GridSpec, t_s: float, dt_s: float, scan: Scan | None = None) -> MoveBaseStep:
        """One control period; the command is always within the acceleration window around
        ``(v_now, w_now)`` (a stop decelerates at the limits, as the base controller does)."""
        out = self._step(pose, v_now, w_now, occupancy, spec, t_s, dt_s, scan)
        dwa = self.cfg.dwa
        dv, dw = dwa.acc_lim_x * dt_s, dwa.acc_lim_theta * dt_s
        v = float(np.clip(out.v_m_s, max(v_now - dv, dwa.min_vel_x),
                          min(v_now + dv, dwa.max_vel_x)))
        w = float(np.clip(out.w_rad_s, max(w_now - dw, -dwa.max_vel_theta),
                          min(w_now + dw, dwa.max_vel_theta)))
        return MoveBaseStep(v, w, out.status, out.mode)

    def _step(self, pose: Pose2D, v_now: float, w_now: float, occupancy: np.ndarray,
              spec: GridSpec, t_s: float, dt_s: float, scan: Scan | None) -> MoveBaseStep:
        cfg, dwa = self.cfg, self.cfg.dwa
        xy = (pose.x_m, pose.y_m)
        if self.mode == "recovery":
            if self.recovery_left_rad <= 0.0:
                self.mode = "controlling"
                self.last_valid_t = self.osc_t = t_s
                self.osc_xy = xy
            else:
                w = rotate_command(self.recovery_left_rad, w_now, dt_s, dwa,
                                   cfg.recovery_yaw_rate_rad_s)
                self.recovery_left_rad -= abs(w) * dt_s
                return MoveBaseStep(0.0, w, "active", "recovery")
        if math.hypot(xy[0] - self.osc_xy[0], xy[1] - self.osc_xy[1]) >= cfg.oscillation_distance_m:
            self.osc_xy, self.osc_t = xy, t_s
        goal = self.path_xy[-1]
        if self.mode == "rotate_goal" or math.hypot(goal[0] - xy[0], goal[1] - xy[1]) \
                <= dwa.xy_goal_tolerance_m:
            return self._at_goal(pose, v_now, w_now, t_s, dt_s)
        self.progress = advance_progress(self.path_xy, np.array(xy), self.progress,
                                         cfg.search_window)
        ahead = np.vstack([np.array(xy)[None, :], self.path_xy[self.progress + 1:]])
        half = dwa.local_window_m + dwa.sim_time_s * dwa.max_vel_x
        local = (scan_local_map(scan, pose, spec.resolution_m, half) if scan is not None
                 else local_map(occupancy, spec, xy, half))
        cmd = dwa_command(pose, v_now, w_now, ahead, local, dt_s, dwa)
        if cmd.valid:
            self.last_valid_t = t_s
        stuck = (t_s - self.osc_t > cfg.oscillation_timeout_s
                 or t_s - self.last_valid_t > cfg.controller_patience_s)
        if stuck:
            return self._recover(w_now, t_s, dt_s)
        return MoveBaseStep(cmd.v_m_s, cmd.w_rad_s, "active", "controlling")

    def _at_goal(self, pose: Pose2D, v_now: float, w_now: float, t_s: float,
                 dt_s: float) -> MoveBaseStep:
        dwa = self.cfg.dwa
        err = float(wrap_angle(self.goal_yaw - pose.yaw_rad))
        if not self.cfg.rotate_to_goal_yaw or abs(err) <= dwa.yaw_goal_tolerance_rad:
            return MoveBaseStep(0.0, 0.0, "reached", "controlling")
        self.mode = "rotate_goal"
        if v_now > 1e-3:  # stop first, at the acceleration limit
            return MoveBaseStep(max(v_now - dwa.acc_lim_x * dt_s, 0.0), 0.0, "active",
                                "rotate_goal")
        self.osc_t = t_s  # turning to the goal yaw is not an oscillation
        return MoveBaseStep(0.0, rotate_command(err, w_now, dt_s, dwa), "active", "rotate_goal")

    def _recover(self, w_now: float, t_s: float, dt_s: float) -> MoveBaseStep:
        if self.n_recoveries >= self.cfg.max_recoveries:
            return MoveBaseStep(0.0, 0.0, "aborted", "controlling")
        self.n_recoveries += 1
        self.mode = "recovery"
        self.recovery_left_rad = 2.0 * math.pi
        w = rotate_command(self.recovery_left_rad, w_now, dt_s, self.cfg.dwa,
                           self.cfg.recovery_yaw_rate_rad_s)
        self.recovery_left_rad -= abs(w) * dt_s
        return MoveBaseStep(0.0, w, "active", "recovery")
