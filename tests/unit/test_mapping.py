"""Log-odds mapping and the oracle backend."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hydra.utils import instantiate
from omegaconf import OmegaConf

from eeslam.geometry import world_to_cell
from eeslam.sim.simulator import SimConfig, Simulator
from eeslam.sim.testing import box_room_world
from eeslam.slam.base import SlamBackend, SlamInput
from eeslam.slam.mapping import LogOddsConfig, insert_scan_inplace, logodds_to_ros
from eeslam.slam.oracle import OracleSlam, SupportsKnownCount
from eeslam.types import Pose2D, Scan
from eeslam.world.coverage import completeness, explorable_mask

CONF = Path(__file__).resolve().parents[2] / "eeslam" / "conf"


def _scan(ranges: list[float], n: int = 4) -> Scan:
    return Scan(np.array(ranges, dtype=np.float64), 0.0, 2 * np.pi / n, 0.12, 3.5)


def _cell(spec, x, y):  # type: ignore[no-untyped-def]
    r, c = world_to_cell(spec, np.array([x]), np.array([y]))
    return int(r[0]), int(c[0])


def test_hits_misses_and_once_per_scan() -> None:
    world = box_room_world(4.0, 3.0)
    spec = world.spec
    lo, ros, stamp = LogOddsConfig().new_maps(spec)
    mask = np.ones(spec.shape, dtype=bool)
    cfg = LogOddsConfig(insert_no_return=False)
    pose = Pose2D(1.0, 1.5, 0.0)
    scan = _scan([1.02, np.inf, np.inf, np.inf])  # one beam along +x hitting at x = 2.02
    d = insert_scan_inplace(lo, ros, stamp, 1, mask, spec, pose, scan, cfg)
    l_hit, l_miss = np.log(0.7 / 0.3), np.log(0.4 / 0.6)
    assert lo[_cell(spec, 2.02, 1.5)] == pytest.approx(l_hit)
    assert lo[_cell(spec, 1.5, 1.5)] == pytest.approx(l_miss)
    assert lo[_cell(spec, 1.0, 1.5)] == pytest.approx(l_miss)  # the sensor's own cell is free
    assert lo[_cell(spec, 2.5, 1.5)] == 0.0 and lo[_cell(spec, 1.0, 2.0)] == 0.0  # inf: no clearing
    assert d == 1  # only the hit is "known" after one scan (one miss: p = 0.4 is unknown)
    for k in range(2, 6):
        d += insert_scan_inplace(lo, ros, stamp, k, mask, spec, pose, scan, cfg)
    assert np.array_equal(ros, logodds_to_ros(lo, 0.65, 0.196))  # kept in step
    assert ros[_cell(spec, 2.02, 1.5)] == 100 and ros[_cell(spec, 1.5, 1.5)] == 0
    assert d == int((ros != -1).sum()) == 1 + 20  # hit + the 20 cells of [1.0, 2.0)
    assert lo.max() == pytest.approx(4.0)  # clamped


def test_hit_wins_over_miss_in_the_same_scan() -> None:
    spec = box_room_world(4.0, 3.0).spec
    lo, ros, stamp = LogOddsConfig().new_maps(spec)
    # beam 0 ends at x=2.02, beam 1 (slightly rotated) passes through the same cell
    scan = Scan(np.array([1.02, 1.5]), 0.0, 0.001, 0.12, 3.5)
    insert_scan_inplace(lo, ros, stamp, 1, np.ones(spec.shape, bool), spec, Pose2D(1.0, 1.5, 0.0),
                        scan, LogOddsConfig())
    assert lo[_cell(spec, 2.02, 1.5)] > 0


def test_no_return_beams_clear_the_scan_range_by_default() -> None:
    spec = box_room_world(8.0, 3.0).spec
    lo, ros, stamp = LogOddsConfig().new_maps(spec)
    insert_scan_inplace(lo, ros, stamp, 1, np.ones(spec.shape, bool), spec, Pose2D(1.0, 1.5, 0.0),
                        _scan([np.inf, np.inf, np.inf, np.inf]), LogOddsConfig())
    assert lo[_cell(spec, 4.45, 1.5)] < 0  # range_max = 3.5 m: the backends' min(5 m, range_max)
    assert lo[_cell(spec, 4.55, 1.5)] == 0.0


def test_no_return_range_is_configurable() -> None:
    spec = box_room_world(4.0, 3.0).spec
    lo, ros, stamp = LogOddsConfig().new_maps(spec)
    cfg = LogOddsConfig(insert_no_return=True, no_return_range_m=1.0)
    insert_scan_inplace(lo, ros, stamp, 1, np.ones(spec.shape, bool), spec, Pose2D(1.0, 1.5, 0.0),
                        _scan([np.inf, np.inf, np.inf, np.inf]), cfg)
    assert lo[_cell(spec, 1.9, 1.5)] < 0 and lo[_cell(spec, 1.0, 2.45)] < 0
    assert lo[_cell(spec, 2.1, 1.5)] == 0.0


def test_ros_thresholds() -> None:
    lo = np.log(np.array([[0.66, 0.64, 0.5, 0.2, 0.19]]) / (1 - np.array([0.66, 0.64, 0.5, 0.2,
                                                                             0.19])))
    assert logodds_to_ros(lo, 0.65, 0.196).tolist() == [[100, -1, -1, -1, 0]]
    with pytest.raises(ValueError):
        LogOddsConfig(p_hit=0.4)


def test_oracle_backend_counts_and_protocol() -> None:
    world = box_room_world(4.0, 3.0)
    sim = Simulator(world, SimConfig())
    slam = OracleSlam()
    assert isinstance(slam, SlamBackend) and isinstance(slam, SupportsKnownCount)
    mask = explorable_mask(world)
    slam.set_count_mask(mask)
    st = sim.reset(world.start, np.random.default_rng(0))
    slam.reset(world.spec, st.pose_true, np.random.default_rng(0))
    for k in range(40):
        slam.update(SlamInput(st.odom_delta, st.scan, st.t_s, st.pose_true))
        st = sim.step(np.array([0.6, 0.8]))
        if k % 10 == 0:
            m = completeness(slam.occupancy(), mask)
            assert slam.known_count / mask.sum() == pytest.approx(m)
    assert 0.3 < completeness(slam.occupancy(), mask) <= 1.0
    occ = slam.occupancy().data
    assert (occ[world.occupied] != 0).all()  # never marks a wall free
    assert slam.trajectory().shape == (40, 4)
    assert slam.covariance.shape == (3, 3) and slam.covariance[0, 0] == pytest.approx(1e-4)
    with pytest.raises(ValueError):
        slam.update(SlamInput(st.odom_delta, st.scan, st.t_s, None))


def test_oracle_yaml() -> None:
    slam = instantiate(OmegaConf.load(CONF / "slam" / "oracle.yaml"))
    assert isinstance(slam, OracleSlam) and slam.mapping == LogOddsConfig()


def test_beams_leaving_the_grid_stop_at_its_edge() -> None:
    spec = box_room_world(4.0, 3.0).spec
    lo, ros, stamp = LogOddsConfig().new_maps(spec)
    cfg = LogOddsConfig(insert_no_return=True, no_return_range_m=50.0)
    n = 720
    scan = Scan(np.full(n, np.inf), 0.0, 2 * np.pi / n, 0.12, 3.5)
    insert_scan_inplace(lo, ros, stamp, 1, np.ones(spec.shape, bool), spec,
                        Pose2D(spec.origin_x_m + 0.01, spec.origin_y_m + 0.01, 0.3), scan, cfg)
    assert (lo < 0).sum() > 0.9 * lo.size  # the whole grid is cleared, nothing wrapped around
    assert np.array_equal(ros, logodds_to_ros(lo, 0.65, 0.196))
def test_beam_directions_are_those_of_the_scan() -> None:
    from eeslam.slam.mapping import beam_cos_sin
    from eeslam.types import Scan

    scan = Scan(np.ones(360), -np.pi, 2 * np.pi / 360, 0.12, 3.5)
    cos_a, sin_a = beam_cos_sin(360, -np.pi, 2 * np.pi / 360)
    assert np.array_equal(cos_a, np.cos(scan.angles_rad))
    assert np.array_equal(sin_a, np.sin(scan.angles_rad))
    assert not cos_a.flags.writeable and beam_cos_sin(360, -np.pi, 2 * np.pi / 360)[0] is cos_a
