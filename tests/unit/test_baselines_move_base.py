"""FD's explore_lite cost on a hand-built frontier set; DWA / move_base respect the Burger."""

from __future__ import annotations

import math

import numpy as np
import pytest

from baselines.planning.dwa import DwaConfig, dwa_command, dynamic_window, local_map
from baselines.planning.frontier import find_frontiers, frontier_cost
from baselines.planning.move_base import MoveBase, MoveBaseConfig
from eeslam.geometry import wrap_angle
from eeslam.types import GridSpec, Pose2D

BURGER = DwaConfig()  # turtlebot3_navigation dwa_local_planner_params_burger.yaml
DT = 0.2


def _explore_lite_cost(d_m: float, size_cells: int, res: float) -> float:
    """frontier_search.cpp: potential_scale * min_distance * res - gain_scale * size * res."""
    return 3.0 * d_m * res - 1.0 * size_cells * res


def test_cost_matches_explore_lite_on_a_hand_built_frontier_set() -> None:
    """A known room with three gaps of 6, 12 and 30 cells at known distances."""
    res = 0.05
    spec = GridSpec(res, 0.0, 0.0, 120, 80)
    g = np.full(spec.shape, -1, dtype=np.int8)
    g[10:70, 10:110] = 0
    g[9, 9:111] = g[70, 9:111] = 100
    g[9:71, 9] = g[9:71, 110] = 100
    gaps = {6: (70, slice(20, 26)), 12: (70, slice(60, 72)), 30: (9, slice(40, 70))}
    for _, (row, cols) in gaps.items():
        g[row, cols] = 0
    robot = (1.0, 1.0)
    fr = find_frontiers(g, spec, robot, min_frontier_size_m=0.25)
    assert sorted(f.size for f in fr) == [6, 12, 30]
    for f in fr:
        row = 71 if f.nearest_xy_m[1] > 2.0 else 8
        cols = np.arange(spec.nx)[gaps[f.size][1]]
        xs = (cols + 0.5) * res
        y = (row + 0.5) * res
        d = float(np.min(np.hypot(xs - robot[0], y - robot[1])))
        assert f.min_distance_m == pytest.approx(d)
        assert f.cost == pytest.approx(_explore_lite_cost(d, f.size, res))
        assert f.cost == pytest.approx(frontier_cost(d, f.size, res))
    assert [f.size for f in fr] == [30, 12, 6]  # sorted by cost: size dominates
    assert find_frontiers(g, spec, robot, min_frontier_size_m=0.35)[-1].size == 12  # 6*0.05 < .35


def _box(n: int = 80) -> tuple[np.ndarray, GridSpec]:
    spec = GridSpec(0.05, 0.0, 0.0, n, n)
    g = np.zeros(spec.shape, dtype=np.int8)
    g[0, :] = g[-1, :] = g[:, 0] = g[:, -1] = 100
    return g, spec


def test_dwa_commands_respect_the_burger_limits() -> None:
    g, spec = _box()
    rng = np.random.default_rng(0)
    for _ in range(200):
        pose = Pose2D(float(rng.uniform(0.6, 3.4)), float(rng.uniform(0.6, 3.4)),
                      float(rng.uniform(-np.pi, np.pi)))
        v0 = float(rng.uniform(0.0, BURGER.max_vel_x))
        w0 = float(rng.uniform(-BURGER.max_vel_theta, BURGER.max_vel_theta))
        goal = rng.uniform(0.5, 3.5, size=2)
        path = np.linspace([pose.x_m, pose.y_m], goal, 30)
        cmd = dwa_command(pose, v0, w0, path, local_map(g, spec, (pose.x_m, pose.y_m), 2.0),
                          DT, BURGER)
        assert cmd.valid
        assert 0.0 <= cmd.v_m_s <= BURGER.max_vel_x + 1e-9
        assert abs(cmd.w_rad_s) <= BURGER.max_vel_theta + 1e-9
        assert abs(cmd.v_m_s - v0) <= BURGER.acc_lim_x * DT + 1e-9
        assert abs(cmd.w_rad_s - w0) <= BURGER.acc_lim_theta * DT + 1e-9
        # drive or turn decisively (SimpleTrajectoryGenerator's min_vel_trans / min_vel_theta),
        # or spin up as fast as the window allows
        w_edge = min(abs(w0) + BURGER.acc_lim_theta * DT, BURGER.max_vel_theta)
        assert (cmd.v_m_s >= BURGER.min_vel_trans - 1e-4
                or abs(cmd.w_rad_s) >= min(BURGER.min_vel_theta, w_edge) - 1e-4)


def test_dynamic_window_is_the_acceleration_box() -> None:
    v, w = dynamic_window(0.1, 0.0, DT, BURGER)
    assert v.min() >= 0.0 and v.max() == pytest.approx(0.22)
    assert w.min() == pytest.approx(-0.64) and w.max() == pytest.approx(0.64)


def _drive(mb: MoveBase, g: np.ndarray, spec: GridSpec, pose: Pose2D,
           n: int) -> tuple[list[tuple[float, float, str]], Pose2D]:
    v = w = 0.0
    out = []
    for k in range(n):
        step = mb.step(pose, v, w, g, spec, k * DT, DT)
        assert abs(step.v_m_s - v) <= BURGER.acc_lim_x * DT + 1e-9
        assert abs(step.w_rad_s - w) <= BURGER.acc_lim_theta * DT + 1e-9
        assert 0.0 <= step.v_m_s <= 0.22 + 1e-9 and abs(step.w_rad_s) <= 2.75 + 1e-9
        v, w = step.v_m_s, step.w_rad_s
        out.append((v, w, step.status))
        if step.status != "active":
            break
        yaw = pose.yaw_rad + w * DT
        pose = Pose2D(pose.x_m + v * DT * math.cos(pose.yaw_rad + 0.5 * w * DT),
                      pose.y_m + v * DT * math.sin(pose.yaw_rad + 0.5 * w * DT),
                      float(wrap_angle(yaw)))
    return out, pose


def test_move_base_turns_to_the_path_drives_and_rotates_to_the_goal_yaw() -> None:
    g, spec = _box()
    mb = MoveBase(MoveBaseConfig())
    start = Pose2D(0.8, 0.8, math.pi)  # facing away from the goal
    mb.set_goal(np.linspace([0.8, 0.8], [3.0, 3.0], 50), 0.0, 0.0, (0.8, 0.8))
    steps, end = _drive(mb, g, spec, start, 400)
    assert steps[-1][2] == "reached"
    assert math.hypot(end.x_m - 3.0, end.y_m - 3.0) <= BURGER.xy_goal_tolerance_m + 0.03
    assert abs(wrap_angle(end.yaw_rad)) <= BURGER.yaw_goal_tolerance_rad
    # facing away: it turns hard (|w| up to min_vel_theta and beyond) within the first 2 s
    assert max(abs(w) for _, w, _ in steps[:10]) >= BURGER.min_vel_theta
    assert max(v for v, _, _ in steps) == pytest.approx(0.22)


def test_move_base_recovers_then_aborts_when_the_path_is_walled_off() -> None:
    g, spec = _box()
    g[:, 40] = 100  # a wall across the box between robot and goal
    mb = MoveBase(MoveBaseConfig())
    mb.set_goal(np.linspace([0.8, 2.0], [3.2, 2.0], 50), 0.0, 0.0, (0.8, 2.0))
    steps, _ = _drive(mb, g, spec, Pose2D(0.8, 2.0, 0.0), 2000)
    assert steps[-1][2] == "aborted"
    assert mb.n_recoveries == MoveBaseConfig().max_recoveries


def test_dwa_escapes_from_inside_the_padding_without_getting_closer() -> None:
    """Stopped 0.15 m from a wall (inside the 0.205 m padded footprint), with the path leading
    away: DWA drives away instead of finding no valid trajectory; nothing that gets closer is
    allowed."""
    from baselines.planning.dwa import DwaConfig, dwa_command, local_map, trajectory_valid
    from eeslam.types import GridSpec, Pose2D

    spec = GridSpec(resolution_m=0.05, origin_x_m=0.0, origin_y_m=0.0, nx=80, ny=80)
    grid = np.zeros(spec.shape, dtype=np.int8)
    grid[:, 40:] = 100                                   # a wall at x = 2.0 m
    pose = Pose2D(2.0 - 0.15, 2.0, np.pi)                # facing away from it
    local = local_map(grid, spec, (pose.x_m, pose.y_m), 1.5)
    away = np.column_stack([np.linspace(1.8, 0.8, 21), np.full(21, 2.0)])
    cmd = dwa_command(pose, 0.0, 0.0, away, local, 0.2, DwaConfig())
    assert cmd.valid and cmd.v_m_s > 0.0
    cfg = DwaConfig()                                    # padded footprint 0.205 m
    clearance = np.array([[0.15, 0.16, 0.20], [0.15, 0.14, 0.13], [0.15, 0.12, 0.10],
                          [0.30, 0.25, 0.21]])
    np.testing.assert_array_equal(trajectory_valid(clearance, 0.15, cfg),
                                  [True, False, False, True])
    np.testing.assert_array_equal(trajectory_valid(clearance, 0.30, cfg),
                                  [False, False, False, True])   # outside the padding: as before
