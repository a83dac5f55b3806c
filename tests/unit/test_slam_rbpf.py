"""RBPF: copy-on-write tiled maps, resampling, tracking a simulated path, covariance."""

from __future__ import annotations

import numpy as np
import pytest

from eeslam.slam.base import SlamBackend, SlamInput
from eeslam.slam.rbpf import RbpfSlam, systematic_resample
from eeslam.slam.rbpf_kernels import free_back_points, hill_climb, lattice_search
from eeslam.slam.scan_points import scan_to_points, voxel_filter
from eeslam.slam.synthetic import make_sequence, odometry_path
from eeslam.slam.tiled_map import UNKNOWN, TiledMaps
from eeslam.types import Pose2D


def test_tiled_maps_copy_on_write() -> None:
    m = TiledMaps(3, 64, 64, tile=16, capacity=2)
    ends = np.array([[10.5, 40.5], [50.5, 50.5]])
    m.insert(0, np.array([10.5, 10.5]), ends, np.array([True, False]), 800, -400, -2000, 3000)
    m.share_from(0)
    shared = m.tiles_in_use
    assert shared > 0 and np.all(m.tables[1] == m.tables[0])
    m.insert(1, np.array([10.5, 10.5]), ends[:1], np.array([True]), 800, -400, -2000, 3000)
    d0, d1, d2 = m.dense(0), m.dense(1), m.dense(2)
    assert d0[10, 40] == 800 and d1[10, 40] == 1600 and d2[10, 40] == 800
    assert d0[10, 20] == -400 and d0[63, 63] == UNKNOWN
    assert d0[50, 50] == UNKNOWN  # end of a no-return ray is not marked
    # only the tiles particle 1 touched were copied
    assert shared < m.tiles_in_use < 2 * shared
    m.resample(np.array([1, 1, 1]))
    assert np.all(m.dense(2) == d1) and m.tiles_in_use == shared


def test_systematic_resample_keeps_heavy_particles() -> None:
    rng = np.random.default_rng(0)
    idx = systematic_resample(np.array([0.0, 0.5, 0.25, 0.25]), rng)
    assert idx.shape == (4,) and 0 not in idx and np.sum(idx == 1) == 2


def test_rbpf_tracks_better_than_odometry() -> None:
    rng = np.random.default_rng(5)
    world, truth, deltas, scans = make_sequence(rng, yaw_bias_rad=0.006, step_m=0.15,
                                                laps=0.6)
    slam = RbpfSlam(particles={"n_particles": 8})
    assert isinstance(slam, SlamBackend)
    slam.reset(world.spec, Pose2D.from_array(truth[0]), np.random.default_rng(1))
    for d, s in zip(deltas, scans):
        slam.update(SlamInput(Pose2D.from_array(d), s, s.stamp_s))
    tr = slam.trajectory()
    assert tr.shape == (len(scans), 4)
    odo = odometry_path(truth[0], deltas)
    err = np.hypot(*(tr[:, 1:3] - truth[:, :2]).T)
    err_odo = np.hypot(*(odo[:, :2] - truth[:, :2]).T)
    assert err_odo[-1] > 0.3
    assert err[-1] < 0.3 * err_odo[-1] and err.max() < 0.15
    cov = slam.covariance
    assert cov.shape == (3, 3) and np.allclose(cov, cov.T)
    assert np.all(np.linalg.eigvalsh(cov) >= -1e-12)
    occ = slam.occupancy()
    assert set(np.unique(occ.data)).issubset({-1, 0, 100})
    hit = occ.data == 100
    from scipy.ndimage import binary_dilation

    assert hit.sum() > 100 and binary_dilation(world.occupied, iterations=2)[hit].mean() > 0.9
    assert (occ.data == 0).sum() > 2000


def test_search_window_grows_with_the_motion_since_the_last_processed_scan() -> None:
    slam = RbpfSlam()
    o = slam.opts.search_window
    slam.travel_m, slam.turn_rad = 0.0, 0.0
    lin0, ang0 = slam.search_window()
    assert (lin0, ang0) == pytest.approx((o.linear_window_m, np.radians(o.angular_window_deg)))
    slam.travel_m, slam.turn_rad = 1.0, 0.5
    lin1, ang1 = slam.search_window()
    assert lin1 == pytest.approx(o.linear_window_m + o.linear_window_per_m)
    assert ang1 == pytest.approx(np.radians(o.angular_window_deg + o.angular_window_deg_per_m)
                                 + o.angular_window_per_rad * 0.5)
    slam.travel_m = 100.0
    assert slam.search_window() == pytest.approx(
        (o.max_linear_window_m, np.radians(o.max_angular_window_deg)))


def test_lattice_search_recovers_an_offset_hill_climbing_cannot() -> None:
    """A prediction 0.3 m and 9 deg off: the lattice search lands within one lattice step of
    the true pose; hill climbing from the prediction alone stays in a wrong basin."""
    world, truth, _, scans = make_sequence(np.random.default_rng(0), laps=0.3)
    spec = world.spec
    maps = TiledMaps(1, spec.ny, spec.nx)
    for p, s in zip(truth[:20], scans[:20]):  # the map from true poses
        hits, misses = scan_to_points(s, 30.0, 3.0)
        maps.insert_all(p[None], np.vstack([hits, misses]),
                        np.r_[np.ones(len(hits), bool), np.zeros(len(misses), bool)],
                        (spec.origin_x_m, spec.origin_y_m), spec.resolution_m,
                        847, -405, -1992, 3476)
    true = truth[25]
    hits, _ = scan_to_points(scans[25], 30.0, 3.0)
    pts = np.ascontiguousarray(voxel_filter(hits, 0.1))
    back = free_back_points(pts, spec.resolution_m * 1.42)
    kx = (spec.origin_x_m, spec.origin_y_m, spec.resolution_m, 1, 0, 0.05, 0.075)
    pred = true + np.array([0.3, -0.3, np.radians(9.0)])
    var = np.array([0.3, 0.3, 0.1]) ** 2
    found, _ = lattice_search(maps.tables[0], maps.pool, pred, var, pts, back, *kx,
                              0.5, 0.1, np.radians(20.0), np.radians(2.0))
    assert np.hypot(*(found[:2] - true[:2])) < 0.1 and abs(found[2] - true[2]) < np.radians(2.1)
    climbed, _ = hill_climb(maps.tables[0], maps.pool, pred, pts, back, *kx, 0.05,
                            np.radians(3.0), 5)
    assert np.hypot(*(climbed[:2] - true[:2])) > 0.15
