"""The laser's mounting from a log alone: the hand–eye solve, and the whole calibration on a
ray-cast log whose laser sits 0.1 m ahead of the base that the odometry describes."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from eeslam.cli.slam_bench import build_backend, main
from eeslam.datasets.carmen import read_laser_log
from eeslam.geometry import se2_between, se2_compose, se2_inverse
from eeslam.sim.lidar import build_cast_grid, cast_rays
from eeslam.sim.testing import multi_room_world
from eeslam.slam.calibration import (
    PRIOR_FREE_GRAPH,
    calibrate_laser_pose,
    solve_laser_pose,
    to_laser_frame,
)
from eeslam.slam.log_runner import spec_for_log
from eeslam.slam.synthetic import loop_path, write_carmen_log, write_relations

MOUNT = np.array([0.1, -0.02, 0.0])


def _increments(rng: np.random.Generator, n: int) -> np.ndarray:
    """Base increments of a robot that drives (up to 0.5 m) and turns on the spot."""
    turn = rng.random(n) < 0.5
    d = np.where(turn, rng.uniform(0.0, 0.02, n), rng.uniform(0.1, 0.5, n))
    yaw = np.where(turn, rng.uniform(-0.6, 0.6, n), rng.normal(0.0, 0.05, n))
    return np.column_stack([d, rng.normal(0.0, 0.005, n), yaw])


def test_to_laser_frame_moves_an_offset_laser_along_the_arc_of_a_turn() -> None:
    turn = np.array([[0.0, 0.0, np.pi / 2]])
    assert np.allclose(to_laser_frame(turn, np.zeros(3)), turn)
    # a quarter turn about the base: the laser 0.1 m ahead ends 0.1 m left and 0.1 m back of
    # where it was, in its own earlier frame
    assert np.allclose(to_laser_frame(turn, MOUNT * [1, 0, 0]), [[-0.1, 0.1, np.pi / 2]])


@pytest.mark.parametrize("estimate_yaw", [False, True])
def test_hand_eye_solve_recovers_the_mount_despite_noise_and_outliers(estimate_yaw: bool
                                                                      ) -> None:
    rng = np.random.default_rng(0)
    mount = MOUNT + [0.0, 0.0, np.radians(3.0) if estimate_yaw else 0.0]
    o = _increments(rng, 400)
    s = to_laser_frame(o, mount)
    s[:, :2] += rng.normal(0.0, 0.005, (400, 2))      # scan-matching noise
    bad = rng.choice(400, 40, replace=False)          # 10 % failed matches
    s[bad, :2] += rng.uniform(-0.5, 0.5, (40, 2))
    cal = solve_laser_pose(o, s, estimate_yaw=estimate_yaw)
    assert np.allclose(cal.laser_pose[:2], mount[:2], atol=0.005)
    assert abs(cal.laser_pose[2] - mount[2]) < np.radians(0.5)
    assert cal.odometry_scale == pytest.approx(1.0, abs=0.02)
    assert cal.pairs == 400


def test_hand_eye_solve_refuses_a_robot_that_never_turned() -> None:
    o = np.column_stack([np.full(10, 0.3), np.zeros(10), np.zeros(10)])
    with pytest.raises(ValueError, match="not observable"):
        solve_laser_pose(o, o)
    with pytest.raises(ValueError, match="N >= 3"):
        solve_laser_pose(o[:2], o[:2])


def _offset_laser_log(tmp_path: Path) -> tuple[Path, Path, np.ndarray]:
    """A CARMEN log: scans ray cast from a laser at ``MOUNT`` on a base that drives the loop of
    the 15 × 9 m plan and turns on the spot every 4th scan; odometry = the base's true poses
    with a yaw bias. Also relations between the laser's poses."""
    world = multi_room_world(0.05)
    path = loop_path(0.25, 1.0)
    base = [path[0]]
    for i, p in enumerate(path[1:], 1):
        if i % 4 == 0:                           # turn 0.5 rad away and back on the spot
            base += [se2_compose(base[-1], [0.0, 0.0, 0.5]), base[-1]]
        base.append(p)
    base_a = np.array(base)
    laser = se2_compose(base_a, MOUNT)
    angles = np.radians(np.arange(180) - 90.0)
    ranges = cast_rays(build_cast_grid(world.occupied, world.spec), laser, angles, 3.5)
    d = se2_between(base_a[:-1], base_a[1:])
    d[:, 2] += 0.005
    odom = [base_a[0]]
    for step in d:
        odom.append(se2_compose(odom[-1], step))
    log = write_carmen_log(tmp_path / "offset.log", np.array(odom), ranges)
    rel = write_relations(tmp_path / "offset.relations", laser,
                          [(i, i + 1) for i in range(len(laser) - 1)])
    return log, rel, laser


def test_calibration_finds_the_mount_of_a_ray_cast_log(tmp_path: Path) -> None:
    log, _, _ = _offset_laser_log(tmp_path)
    lg = read_laser_log(log)
    cal = calibrate_laser_pose(build_backend("graph", PRIOR_FREE_GRAPH), lg,
                               spec_for_log(lg, 0.05, 5.0))
    assert np.allclose(cal.laser_pose[:2], MOUNT[:2], atol=0.02), cal
    assert cal.laser_pose[2] == 0.0                     # the yaw is held by default


def test_cli_laser_pose_auto_and_given(tmp_path: Path, capsys: pytest.CaptureFixture[str]
                                       ) -> None:
    log, rel, _ = _offset_laser_log(tmp_path)
    base = ["--log", str(log), "--relations", str(rel), "--backend", "graph",
            "--margin-m", "5", "--no-progress"]
    assert main(base) == 0
    plain = json.loads(capsys.readouterr().out)
    assert main([*base, "--laser-pose", "auto"]) == 0
    auto = json.loads(capsys.readouterr().out)
    assert auto["laser_pose"] == "auto"
    assert auto["laser_calibration"]["laser_x_m"] == pytest.approx(0.1, abs=0.02)
    # consecutive relations of the laser: turning on the spot moves it 0.05 m; with the
    # mount the odometry reference predicts that, without it does not
    assert auto["odometry_trans_error_mean_m"] < 0.5 * plain["odometry_trans_error_mean_m"]
    assert main([*base, "--laser-pose", "0.1,-0.02,0"]) == 0
    given = json.loads(capsys.readouterr().out)
    assert given["laser_pose"] == [0.1, -0.02, 0.0]
    assert given["odometry_trans_error_mean_m"] < 0.01


@pytest.mark.parametrize("bad", ["0.1,0", "a,b,c", "0.1,0,nan"])
def test_cli_refuses_a_bad_laser_pose_in_one_line(tmp_path: Path, bad: str,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    log, rel, _ = _offset_laser_log(tmp_path)
    rc = main(["--log", str(log), "--relations", str(rel), "--backend", "graph",
               "--laser-pose", bad])
    assert rc == 2
    err = capsys.readouterr().err.strip()
    assert "--laser-pose" in err and "\n" not in err and "Traceback" not in err


def test_to_laser_frame_inverts_with_the_inverse_mount() -> None:
    o = _increments(np.random.default_rng(1), 20)
    back = to_laser_frame(to_laser_frame(o, MOUNT), se2_inverse(MOUNT))
    assert np.allclose(back, o)
