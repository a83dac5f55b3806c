"""Simulator: stepping, odometry drift, collision rules, batching, config."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hydra.utils import instantiate
from omegaconf import OmegaConf

from eeslam.errors import EeslamInputError
from eeslam.geometry import se2_compose
from eeslam.sim.simulator import (
    BatchSimulator,
    SimConfig,
    Simulator,
    footprint_collides,
    step_batch,
)
from eeslam.sim.testing import box_room_world, l_room_world
from eeslam.types import Pose2D

CONF = Path(__file__).resolve().parents[2] / "eeslam" / "conf"
EXACT = {"odom_alpha1": 0.0, "odom_alpha2": 0.0, "odom_alpha3": 0.0, "odom_alpha4": 0.0,
         "range_noise_std_m": 0.0}


def test_straight_drive_without_noise() -> None:
    sim = Simulator(box_room_world(4.0, 3.0), SimConfig(**EXACT))
    st = sim.reset(Pose2D(1.0, 1.5, 0.0), np.random.default_rng(0))
    assert st.t_s == 0.0 and not st.collided
    assert st.scan.ranges_m[0] == pytest.approx(3.0) and st.scan.ranges_m[180] == pytest.approx(1.0)
    for _ in range(10):
        st = sim.step(np.array([1.0, 0.0]))
    assert st.t_s == pytest.approx(2.0)
    assert st.pose_true.x_m == pytest.approx(1.0 + 0.22 * 2.0)
    assert st.pose_odom == st.pose_true or st.pose_odom.x_m == pytest.approx(st.pose_true.x_m)
    assert st.odom_delta.x_m == pytest.approx(0.044) and st.odom_delta.y_m == pytest.approx(0.0)
    assert st.scan.ranges_m[0] == pytest.approx(3.0 - 0.44)


def test_odometry_drifts_and_delta_is_consistent() -> None:
    cfg = SimConfig(odom_alpha1=0.05, odom_alpha2=0.05, odom_alpha3=0.05, odom_alpha4=0.05)
    sim = Simulator(box_room_world(4.0, 3.0), cfg)
    st = sim.reset(Pose2D(1.0, 1.5, 0.0), np.random.default_rng(1))
    prev = st.pose_odom
    for _ in range(20):
        st = sim.step(np.array([0.5, 0.3]))
        composed = se2_compose(prev.as_array(), st.odom_delta.as_array())
        assert composed == pytest.approx(st.pose_odom.as_array(), abs=1e-9)
        prev = st.pose_odom
    err = np.hypot(st.pose_odom.x_m - st.pose_true.x_m, st.pose_odom.y_m - st.pose_true.y_m)
    assert err > 1e-3


def test_collision_rules() -> None:
    world = box_room_world(4.0, 3.0)  # wall at x = 4
    foot = Simulator(world, SimConfig(**EXACT))
    paper = Simulator(world, SimConfig(collision_rule="min_range", **EXACT))
    rng = np.random.default_rng(0)
    assert foot.reset(Pose2D(4.0 - 0.10, 1.5, 0.0), rng).collided
    assert not foot.reset(Pose2D(4.0 - 0.11, 1.5, 0.0), rng).collided
    assert paper.reset(Pose2D(4.0 - 0.115, 1.5, 2.0), rng).collided
    assert not paper.reset(Pose2D(4.0 - 0.125, 1.5, 2.0), rng).collided
    # convex wall corner of the L room at (2, 2): the Euclidean distance decides
    l_grid = Simulator(l_room_world(), SimConfig()).grid
    assert not footprint_collides(l_grid, 2.0 - 0.08, 2.0 - 0.08, 0.105)  # 0.113 m away
    assert footprint_collides(l_grid, 2.0 - 0.07, 2.0 - 0.07, 0.105)  # 0.099 m away
    st = foot.reset(Pose2D(3.5, 1.5, 0.0), rng)
    for _ in range(30):
        st = foot.step(np.array([1.0, 0.0]))
        if st.collided:
            break
    assert st.collided and st.pose_true.x_m > 4.0 - 0.105 - 0.045


def test_same_seed_same_scans_and_batch_equals_single() -> None:
    world = box_room_world(4.0, 3.0)
    cfg = SimConfig()
    acts = np.random.default_rng(3).uniform([0, -1], [1, 1], size=(15, 3, 2))
    starts = [Pose2D(1.0, 1.0, 0.0), Pose2D(2.0, 1.5, 1.0), Pose2D(3.0, 2.0, -2.0)]
    singles = [Simulator(world, cfg) for _ in starts]
    batch = BatchSimulator(world, cfg, 3)
    for i, p in enumerate(starts):
        singles[i].reset(p, np.random.default_rng(i))
        batch.reset(i, p, np.random.default_rng(i))
    for a in acts:
        got = batch.step(a)
        for i, s in enumerate(singles):
            want = s.step(a[i])
            assert np.array_equal(got[i].scan.ranges_m, want.scan.ranges_m)
            assert got[i].pose_odom == want.pose_odom and got[i].pose_true == want.pose_true


def test_config_validation_and_yaml() -> None:
    with pytest.raises(EeslamInputError, match="sim.dt_s"):
        SimConfig(dt_s=0.0)
    with pytest.raises(EeslamInputError, match="collision_rule"):
        SimConfig(collision_rule="bumper")  # type: ignore[arg-type]
    with pytest.raises(EeslamInputError, match="range_min_m"):
        SimConfig(range_min_m=4.0)
    cfg = instantiate(OmegaConf.load(CONF / "sim" / "turtlebot3_burger.yaml"))
    assert cfg == SimConfig()


def test_a_wall_nearer_than_the_minimum_range_is_marked_too_close() -> None:
    """The box room's walls are at x = 0 and 4 m; 0.11 m from the east wall the front beam reads
    +inf (below the LDS-01's 0.12 m) and the scan marks it too close; the left beam is a return."""
    sim = Simulator(box_room_world(4.0, 3.0), SimConfig(**EXACT))
    world_east = float(sim.reset(Pose2D(1.0, 1.5, 0.0), np.random.default_rng(0)).scan.ranges_m[0])
    st = sim.reset(Pose2D(1.0 + world_east - 0.11, 1.5, 0.0), np.random.default_rng(0))
    assert np.isposinf(st.scan.ranges_m[0]) and st.scan.too_close is not None
    assert st.scan.too_close[0] and not st.scan.too_close[90]
    assert np.isfinite(st.scan.ranges_m[90])


def test_batch_of_robots_in_different_worlds_casts_each_in_its_own() -> None:
    # training envs that draw a new plan every episode step together: before the fix every
    # robot's scan was cast in the first robot's world
    worlds = [box_room_world(4.0, 3.0), l_room_world(), box_room_world(4.0, 3.0)]
    cfg = SimConfig()
    starts = [Pose2D(1.0, 1.0, 0.0), Pose2D(1.0, 1.0, 0.5), Pose2D(3.0, 2.0, -2.0)]
    singles = [Simulator(w, cfg) for w in worlds]
    batch = [Simulator(w, cfg) for w in worlds]
    for i, p in enumerate(starts):
        singles[i].reset(p, np.random.default_rng(i))
        batch[i].reset(p, np.random.default_rng(i))
    acts = np.random.default_rng(4).uniform([0, -1], [1, 1], size=(10, 3, 2))
    for a in acts:
        got = step_batch(batch, a)
        for i, s in enumerate(singles):
            want = s.step(a[i])
            assert np.array_equal(got[i].scan.ranges_m, want.scan.ranges_m)
            assert got[i].collided == want.collided and got[i].pose_true == want.pose_true
    assert not np.array_equal(got[0].scan.ranges_m, got[1].scan.ranges_m)
