"""Dynamic Window Approach local planner (Fox, Burgard & Thrun 1997) as ROS ``dwa_local_planner``.

One control step (:func:`dwa_command`), with the TurtleBot3 Burger's move_base configuration
(``turtlebot3_navigation/param/dwa_local_planner_params_burger.yaml``, defaults of
:class:`DwaConfig`):

1. **Dynamic window**: ``v`` in ``[v_now - acc_lim_x dt, v_now + acc_lim_x dt]`` clipped to
   ``[min_vel_x, max_vel_x]`` and ``omega`` in ``[w_now - acc_lim_theta dt, ...]`` clipped to
   ``+-max_vel_theta``, sampled on a ``vx_samples x vth_samples`` lattice. As in
   ``SimpleTrajectoryGenerator``, a sample slower than ``min_vel_trans`` that also turns slower
   than ``min_vel_theta`` is not a trajectory (the robot either drives or turns decisively),
   except the window's fastest turn, so that the robot can spin up from standstill.
2. **Roll-out**: each sample is driven at constant ``(v, omega)`` for ``sim_time_s``
   (unicycle, closed form) at ``n_sim_points`` poses.
3. **Scoring** (``DWAPlanner::updatePlanAndLocalCosts`` weights, half scales while the robot is
   farther than ``forward_point_distance_m`` from the goal, alignment terms dropped near it)::

       cost = 0.5 path_distance_bias   * d_path(end)      + 0.5 path_distance_bias * d_path(nose)
            + 0.5 goal_distance_bias   * d_goal(end)      + 0.5 goal_distance_bias * d_goal(nose)
            + occdist_scale * max over the trajectory of costmap_cost(cell)

   with distances in metres (ROS: cells x resolution; ours: within ``forward_point_distance_m``
   of the goal ``d_goal`` and ``d_path`` are taken at the trajectory's closest approach to the
   goal, not its end, or ``min_vel_trans``
   makes every forward arc overshoot and the robot turns on the spot), ``nose`` the point
   ``forward_point_distance_m`` ahead of the end pose, ``d_path`` the Euclidean distance to the
   global path inside the local window and ``d_goal`` to the local goal (the last path point in
   the window). ``costmap_cost`` is costmap_2d's inflation
   ``252 exp(-cost_scaling (d - r_inscribed))`` up to ``inflation_radius_m``; a trajectory whose
   footprint (``inscribed_radius_m + footprint_padding_m``; the padding also absorbs the
   cell-centre distance error of the raster) meets an obstacle is invalid, unless the robot is
   inside the padding already and the trajectory does not get closer (:func:`trajectory_valid`).
4. The cheapest valid sample is the command; none valid means ``(0, 0)`` and ``valid=False``
   (move_base then counts towards its recovery, :mod:`baselines.planning.move_base`).

Differences from ROS, all documented in docs/ASSUMPTIONS.md "FD = explore_lite + move_base":
distances are Euclidean (ROS walks a BFS over the local costmap), the local costmap is the
current scan's end points around the robot (:func:`scan_local_map`, TB3's obstacle layer on
``/scan``; :func:`local_map` builds it from a SLAM map instead), and reversing is off (the env's
action ``v`` is in ``[0, v_max]``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from eeslam.geometry import world_to_cell
from eeslam.types import GridSpec, Pose2D, Scan


@dataclass(frozen=True)
class DwaConfig:
    """``dwa_local_planner`` parameters (SI units); defaults: TurtleBot3 Burger's file."""

    max_vel_x: float = 0.22
    min_vel_x: float = 0.0                # Burger: -0.22; our action space has no reverse
    min_vel_trans: float = 0.11
    max_vel_theta: float = 2.75
    min_vel_theta: float = 1.37
    acc_lim_x: float = 2.5
    acc_lim_theta: float = 3.2
    sim_time_s: float = 1.5
    vx_samples: int = 20
    vth_samples: int = 40
    n_sim_points: int = 10
    path_distance_bias: float = 32.0
    goal_distance_bias: float = 20.0
    occdist_scale: float = 0.02
    forward_point_distance_m: float = 0.325
    xy_goal_tolerance_m: float = 0.05
    yaw_goal_tolerance_rad: float = 0.17
    inscribed_radius_m: float = 0.105     # Burger footprint half width
    footprint_padding_m: float = 0.1      # ours: DWA stays out of the planner's lethal band
    inflation_radius_m: float = 1.0       # TB3 costmap_common_params_burger.yaml
    cost_scaling: float = 3.0
    local_window_m: float = 1.5           # half side of the 3 m x 3 m rolling local costmap


@dataclass(frozen=True)
class DwaCommand:
    """The chosen ``(v, omega)`` (SI) and whether any sampled trajectory was valid."""

    v_m_s: float
    w_rad_s: float
    valid: bool


@dataclass(frozen=True)
class LocalMap:
    """The local window of the SLAM map: obstacle distance (m) of each cell and its geometry.

    ``dist_m`` is float64 ``(h, w)``, ``spec`` the window's own :class:`GridSpec`."""

    dist_m: np.ndarray
    spec: GridSpec


def local_map(occupancy: np.ndarray, spec: GridSpec, xy_m: tuple[float, float],
              half_m: float) -> LocalMap:
    """Obstacle distances in the ``2 half_m`` square around ``xy_m`` (occupied = value >= 50;
    unknown counts as free, as a local costmap that does not track unknown space)."""
    res = spec.resolution_m
    pad = int(np.ceil(half_m / res)) + 2
    r, c = world_to_cell(spec, np.array([xy_m[0]]), np.array([xy_m[1]]))
    r0, c0 = int(r[0]) - pad, int(c[0]) - pad
    size = 2 * pad + 1
    occ = np.ones((size, size), dtype=bool)  # outside the map: obstacle
    rs, cs = max(r0, 0), max(c0, 0)
    re, ce = min(r0 + size, spec.ny), min(c0 + size, spec.nx)
    if re > rs and ce > cs:
        occ[rs - r0 : re - r0, cs - c0 : ce - c0] = occupancy[rs:re, cs:ce] >= 50
    dist = (ndimage.distance_transform_edt(~occ) * res if occ.any()
            else np.full(occ.shape, np.inf))
    wspec = GridSpec(resolution_m=res, origin_x_m=spec.origin_x_m + c0 * res,
                     origin_y_m=spec.origin_y_m + r0 * res, nx=size, ny=size)
    return LocalMap(dist_m=np.asarray(dist, dtype=np.float64), spec=wspec)


def scan_local_map(scan: Scan, pose: Pose2D, resolution_m: float, half_m: float) -> LocalMap:
    """Obstacle distances in the ``2 half_m`` square around the robot from the current scan's
    end points (TurtleBot3's local costmap: an obstacle layer on ``/scan``), placed with the
    pose estimate: robot-relative geometry is exact whatever the SLAM error."""
    pad = int(np.ceil(half_m / resolution_m)) + 2
    size = 2 * pad + 1
    ox = pose.x_m - (pad + 0.5) * resolution_m
    oy = pose.y_m - (pad + 0.5) * resolution_m
    wspec = GridSpec(resolution_m=resolution_m, origin_x_m=ox, origin_y_m=oy, nx=size, ny=size)
    r = np.asarray(scan.ranges_m, dtype=np.float64)
    ok = np.isfinite(r) & (r >= scan.range_min_m) & (r <= scan.range_max_m)
    a = scan.angles_rad[ok] + pose.yaw_rad
    px, py = pose.x_m + r[ok] * np.cos(a), pose.y_m + r[ok] * np.sin(a)
    rows, cols = world_to_cell(wspec, px, py)
    inside = (rows >= 0) & (rows < size) & (cols >= 0) & (cols < size)
    occ = np.zeros((size, size), dtype=bool)
    occ[rows[inside], cols[inside]] = True
    dist = (ndimage.distance_transform_edt(~occ) * resolution_m if occ.any()
            else np.full(occ.shape, np.inf))
    return LocalMap(dist_m=np.asarray(dist, dtype=np.float64), spec=wspec)


def inflation_cost(dist_m: np.ndarray, cfg: DwaConfig) -> np.ndarray:
    """costmap_2d cell cost (0..254) from the obstacle distance: 254 lethal, 253 inscribed,
    ``252 exp(-cost_scaling (d - r_in))`` up to the inflation radius, 0 beyond."""
    d = np.asarray(dist_m, dtype=np.float64)
    cost = np.where(d <= cfg.inflation_radius_m,
                    252.0 * np.exp(-cfg.cost_scaling * np.maximum(d - cfg.inscribed_radius_m, 0.0)),
                    0.0)
    cost = np.where(d <= cfg.inscribed_radius_m, 253.0, cost)
    return np.where(d <= 0.0, 254.0, cost)


def dynamic_window(v_now: float, w_now: float, dt_s: float,
                   cfg: DwaConfig) -> tuple[np.ndarray, np.ndarray]:
    """Flattened ``(v, omega)`` samples reachable within one control period (SI units)."""
    v_lo = max(cfg.min_vel_x, v_now - cfg.acc_lim_x * dt_s)
    v_hi = min(cfg.max_vel_x, v_now + cfg.acc_lim_x * dt_s)
    w_lo = max(-cfg.max_vel_theta, w_now - cfg.acc_lim_theta * dt_s)
    w_hi = min(cfg.max_vel_theta, w_now + cfg.acc_lim_theta * dt_s)
    if v_hi < v_lo:  # outside the limits now: come back at the acceleration limit
        v_lo = v_hi = float(np.clip(v_now, cfg.min_vel_x, cfg.max_vel_x))
    if w_hi < w_lo:
        w_lo = w_hi = float(np.clip(w_now, -cfg.max_vel_theta, cfg.max_vel_theta))
    vs = np.linspace(v_lo, v_hi, max(cfg.vx_samples, 1))
    ws = np.unique(np.append(np.linspace(w_lo, w_hi, max(cfg.vth_samples, 1)),
                             np.clip(0.0, w_lo, w_hi)))
    v, w = np.meshgrid(vs, ws, indexing="ij")
    v, w = v.ravel(), w.ravel()
    # ours: a turn as fast as the window allows also counts, so that the robot can spin up from
    # standstill towards min_vel_theta (ROS escapes by reversing; the env has no reverse)
    spin_up = np.abs(w) >= max(abs(w_lo), abs(w_hi)) - 1e-9
    ok = ((v + 1e-4 >= cfg.min_vel_trans) | (np.abs(w) + 1e-4 >= cfg.min_vel_theta)
          | (spin_up & (np.abs(w) > 1e-6)))
    return v[ok], w[ok]


def rollout(pose: Pose2D, v: np.ndarray, w: np.ndarray, cfg: DwaConfig) -> np.ndarray:
    """Poses ``(S, n_sim_points, 3)`` ``[x, y, yaw]`` of constant-``(v, omega)`` arcs."""
    t = np.linspace(cfg.sim_time_s / cfg.n_sim_points, cfg.sim_time_s, cfg.n_sim_points)
    vv, ww = v[:, None], w[:, None]
    yaw = pose.yaw_rad + ww * t
    straight = np.abs(ww) < 1e-6
    safe_w = np.where(straight, 1.0, ww)
    x = np.where(straight, pose.x_m + vv * t * np.cos(pose.yaw_rad),
                 pose.x_m + vv / safe_w * (np.sin(yaw) - np.sin(pose.yaw_rad)))
    y = np.where(straight, pose.y_m + vv * t * np.sin(pose.yaw_rad),
                 pose.y_m - vv / safe_w * (np.cos(yaw) - np.cos(pose.yaw_rad)))
    return np.stack([x, y, yaw], axis=-1)


def _lookup(field: np.ndarray, spec: GridSpec, x: np.ndarray, y: np.ndarray,
            outside: float) -> np.ndarray:
    r, c = world_to_cell(spec, x, y)
    inside = (r >= 0) & (r < spec.ny) & (c >= 0) & (c < spec.nx)
    out = np.full(x.shape, outside, dtype=np.float64)
    out[inside] = field[r[inside], c[inside]]
    return out


def trajectory_valid(clearance_m: np.ndarray, clearance_now_m: float,
                     cfg: DwaConfig) -> np.ndarray:
    """Which rolled-out trajectories ``(S, n_sim_points)`` of obstacle distances are allowed.

    A trajectory is valid when its padded footprint never meets an obstacle. Inside the
    padding already (``clearance_now_m`` below it, e.g. stopped next to a door jamb), a
    trajectory is also valid when it never brings the footprint closer than it is now and
    never meets the inscribed radius — the escape that costmap_2d's non-lethal inflated cells
    allow in ROS (ours; without it no sample was valid and move_base aborted the goal).
    """
    padded = cfg.inscribed_radius_m + cfg.footprint_padding_m
    low = clearance_m.min(axis=1)
    valid = low > padded
    if clearance_now_m <= padded:
        valid |= (low > cfg.inscribed_radius_m) & (low >= clearance_now_m - 1e-9)
    return np.asarray(valid)


def path_distance(path_xy_m: np.ndarray, window: GridSpec) -> np.ndarray:
    """Euclidean distance (m) from every window cell to the path points inside the window."""
    r, c = world_to_cell(window, path_xy_m[:, 0], path_xy_m[:, 1])
    inside = (r >= 0) & (r < window.ny) & (c >= 0) & (c < window.nx)
    mask = np.ones(window.shape, dtype=bool)
    mask[r[inside], c[inside]] = False
    if mask.all():
        return np.full(window.shape, np.inf)
    return np.asarray(ndimage.distance_transform_edt(mask), dtype=np.float64) * window.resolution_m


def dwa_command(pose: Pose2D, v_now: float, w_now: float, path_xy_m: np.ndarray,
                local: LocalMap, dt_s: float, cfg: DwaConfig) -> DwaCommand:
    """The DWA command that follows ``path_xy_m`` (``(K, 2)`` from the robot on, map frame).

    Parameters
    ----------
    pose
        Robot pose estimate (map frame).
    v_now, w_now
        The robot's current speeds (SI), the centre of the dynamic window.
    path_xy_m
        Global plan ahead of the robot; its last point inside the local window is the local goal.
    local
        :func:`local_map` around the robot.
    dt_s
        Control period (s).
    cfg
        Planner parameters.
    """
    v, w = dynamic_window(v_now, w_now, dt_s, cfg)
    if v.size == 0 or path_xy_m.shape[0] == 0:
        return DwaCommand(0.0, 0.0, False)
    win = local.spec
    half = cfg.local_window_m
    in_win = (np.abs(path_xy_m[:, 0] - pose.x_m) <= half) & (np.abs(path_xy_m[:, 1] - pose.y_m)
                                                             <= half)
    idx = np.flatnonzero(in_win)
    last = int(idx[np.flatnonzero(np.diff(idx) > 1)[0]] if np.any(np.diff(idx) > 1)
               else idx[-1]) if idx.size else 0
    local_path = path_xy_m[: last + 1]
    goal = path_xy_m[last]
    traj = rollout(pose, v, w, cfg)
    x, y = traj[..., 0], traj[..., 1]
    clearance = _lookup(local.dist_m, win, x, y, outside=0.0)
    valid = trajectory_valid(clearance, float(_lookup(local.dist_m, win, np.array([pose.x_m]),
                                                      np.array([pose.y_m]), 0.0)[0]), cfg)
    if not valid.any():
        return DwaCommand(0.0, 0.0, False)
    occ_cost = inflation_cost(clearance, cfg).max(axis=1)
    d_path_field = path_distance(local_path, win)
    end_x, end_y, end_yaw = x[:, -1], y[:, -1], traj[:, -1, 2]
    nose_x = end_x + cfg.forward_point_distance_m * np.cos(end_yaw)
    nose_y = end_y + cfg.forward_point_distance_m * np.sin(end_yaw)
    far = 4.0 * half
    d_path = _lookup(d_path_field, win, end_x, end_y, far)
    d_path_nose = _lookup(d_path_field, win, nose_x, nose_y, far)
    d_goal = np.hypot(end_x - goal[0], end_y - goal[1])
    d_goal_nose = np.hypot(nose_x - goal[0], nose_y - goal[1])
    near_goal = np.hypot(pose.x_m - path_xy_m[-1, 0], pose.y_m - path_xy_m[-1, 1]) \
        <= cfg.forward_point_distance_m
    align = 0.0 if near_goal else 0.5
    if near_goal:  # ours: the closest approach counts, so a pass over the goal beats a spin
        gap = np.hypot(x - goal[0], y - goal[1])
        k_min = np.argmin(gap, axis=1)
        rows = np.arange(gap.shape[0])
        d_goal = gap[rows, k_min]
        d_path = _lookup(d_path_field, win, x[rows, k_min], y[rows, k_min], far)
    cost = (0.5 * cfg.path_distance_bias * d_path + align * cfg.path_distance_bias * d_path_nose
            + 0.5 * cfg.goal_distance_bias * d_goal
            + align * cfg.goal_distance_bias * d_goal_nose
            + cfg.occdist_scale * occ_cost)
    cost = np.where(valid, cost, np.inf)
    k = int(np.argmin(cost))
    return DwaCommand(float(v[k]), float(w[k]), True)


def rotate_command(yaw_err_rad: float, w_now: float, dt_s: float, cfg: DwaConfig,
                   w_max_rad_s: float | None = None) -> float:
    """In-place rotation towards ``yaw_err_rad`` (DWA's stop-and-rotate at the goal, and
    move_base's rotate recovery): ``|omega| >= min_vel_theta`` unless that overshoots, within
    the acceleration window and ``max_vel_theta`` (or ``w_max_rad_s``)."""
    w_cap = cfg.max_vel_theta if w_max_rad_s is None else min(cfg.max_vel_theta, w_max_rad_s)
    # the speed from which the robot can still stop at the target: v^2 = 2 a |err|
    w_target = np.sign(yaw_err_rad) * min(w_cap, np.sqrt(2 * cfg.acc_lim_theta
                                                         * abs(yaw_err_rad)))
    if abs(w_target) < cfg.min_vel_theta and abs(yaw_err_rad) > 1e-3:
        w_target = np.sign(yaw_err_rad) * min(cfg.min_vel_theta, abs(yaw_err_rad) / dt_s)
    step = cfg.acc_lim_theta * dt_s
    return float(np.clip(w_target, w_now - step, w_now + step))
