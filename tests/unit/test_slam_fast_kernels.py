"""The issue-#19 speed-ups compute the same numbers as the computations they replace: the
pyramid, the smeared matching grid and the submap's probability cache (graph); the hill climb
that skips the move back, the likelihood without the score and stopped once beaten, and the
resampled twins' shared match and map update (rbpf)."""

from __future__ import annotations

import math

import numpy as np

from eeslam.slam.rbpf import RbpfSlam
from eeslam.slam.rbpf_kernels import (
    _evaluate,
    free_back_points,
    hill_climb,
    propagate_particles,
    score_and_likelihood,
)
from eeslam.slam.scan_matching import precompute_pyramid, quantise, smear_grid
from eeslam.slam.scan_points import scan_to_points, voxel_filter
from eeslam.slam.synthetic import make_sequence
from eeslam.slam.tiled_map import TiledMaps
from eeslam.types import Pose2D


def _pyramid_reference(prob: np.ndarray, levels: int, p_min: float) -> np.ndarray:
    """The pyramid by NumPy max-pooling: the reference ``precompute_pyramid`` is tested against."""
    pad = 2 ** (levels - 1)
    base = np.pad(quantise(prob), pad, constant_values=quantise(p_min))
    out = [base]
    for h in range(1, levels):
        w = 2 ** (h - 1)
        cur = out[-1]
        col = cur.copy()
        col[:-w] = np.maximum(cur[:-w], cur[w:])
        nxt = col.copy()
        nxt[:, :-w] = np.maximum(col[:, :-w], col[:, w:])
        out.append(nxt)
    return np.stack(out)


def test_pyramid_equals_numpy_max_pooling() -> None:
    rng = np.random.default_rng(1)
    for levels in (1, 2, 3, 4):
        for shape in ((1, 1), (3, 17), (40, 29)):
            prob = rng.uniform(0.0, 1.0, size=shape).astype(np.float32)
            pyr, pad = precompute_pyramid(prob, levels, 0.12)
            assert pad == 2 ** (levels - 1)
            np.testing.assert_array_equal(pyr, _pyramid_reference(prob, levels, 0.12))
            known = rng.random(shape) < 0.6
            masked, _ = precompute_pyramid(prob, levels, 0.12, known)
            np.testing.assert_array_equal(masked, _pyramid_reference(
                np.where(known, prob, np.float32(0.12)), levels, 0.12))


def _climb_reference(table, pool, start, pts, back, kx, lin, ang, n_ref):  # type: ignore[no-untyped-def]
    """GMapping's ``optimize`` evaluating all six moves every time (the old hill climb)."""
    x = start.copy()
    best, _ = score_and_likelihood(table, pool, x, pts, back, *kx)
    ref = 0
    while ref < n_ref:
        cand, improved = x.copy(), False
        for move in range(6):
            y = x.copy()
            y[move // 2] += (lin if move < 4 else ang) * (1 if move % 2 == 0 else -1)
            sc, _ = score_and_likelihood(table, pool, y, pts, back, *kx)
            if sc > best:
                best, cand, improved = sc, y, True
        if improved:
            x = cand
        else:
            lin, ang, ref = lin * 0.5, ang * 0.5, ref + 1
    return x, best


def _mapped_scene():  # type: ignore[no-untyped-def]
    world, truth, _, scans = make_sequence(np.random.default_rng(0), laps=0.3)
    spec = world.spec
    maps = TiledMaps(1, spec.ny, spec.nx)
    for p, s in zip(truth[:15], scans[:15]):
        hits, misses = scan_to_points(s, 30.0, 3.0)
        maps.insert_all(p[None], np.vstack([hits, misses]),
                        np.r_[np.ones(len(hits), bool), np.zeros(len(misses), bool)],
                        (spec.origin_x_m, spec.origin_y_m), spec.resolution_m,
                        847, -405, -1992, 3476)
    hits, _ = scan_to_points(scans[18], 30.0, 3.0)
    pts = np.ascontiguousarray(voxel_filter(hits, 0.1))
    back = free_back_points(pts, spec.resolution_m * 1.42)
    kx = (spec.origin_x_m, spec.origin_y_m, spec.resolution_m, 1, 0, 0.05, 0.075)
    return maps, truth[18], pts, back, kx


def test_hill_climb_and_likelihood_equal_the_old_computation() -> None:
    maps, true, pts, back, kx = _mapped_scene()
    rng = np.random.default_rng(2)
    for _ in range(25):
        start = true + rng.normal(0.0, [0.1, 0.1, 0.05])
        got = hill_climb(maps.tables[0], maps.pool, start, pts, back, *kx, 0.05,
                         math.radians(3.0), 3)
        want = _climb_reference(maps.tables[0], maps.pool, start, pts, back, kx, 0.05,
                                math.radians(3.0), 3)
        assert np.array_equal(got[0], want[0]) and got[1] == want[1]
        _, lik = score_and_likelihood(maps.tables[0], maps.pool, start, pts, back, *kx)
        assert _evaluate(maps.tables[0], maps.pool, start, pts, back, *kx, False, 0.0,
                         -np.inf) == (0.0, lik)
        for beat in (lik - 1.0, lik - 1e-12, lik, lik + 0.5):  # stopped early only when beaten
            _, part = _evaluate(maps.tables[0], maps.pool, start, pts, back, *kx, False, 0.25,
                                beat)
            assert (part + 0.25 > beat) == (lik + 0.25 > beat) and part >= lik
            assert part == lik or part + 0.25 <= beat


def test_twins_share_match_proposal_and_map_update() -> None:
    """Resampled copies (same pose, same table): propagating and inserting with ``twins`` gives
    the poses, increments and maps of doing every particle on its own."""
    maps, true, pts, back, kx = _mapped_scene()
    n = 6
    rng = np.random.default_rng(3)
    base = true + np.array([0.04, -0.03, 0.02])
    parents = np.array([0, 0, 1, 0, 2, 1])
    poses0 = base + rng.normal(0.0, 0.01, (3, 3))[parents]
    z1, z2 = rng.standard_normal((n, 3)), rng.standard_normal((n, 3))
    delta, var = np.array([0.1, 0.0, 0.02]), np.array([1e-3, 1e-3, 1e-4])
    slam = RbpfSlam(particles={"n_particles": n})
    world_spec = make_sequence(np.random.default_rng(0), laps=0.3)[0].spec
    slam.reset(world_spec, Pose2D(0.0, 0.0, 0.0), np.random.default_rng(0))
    slam.maps = TiledMaps(n, maps.ny, maps.nx)
    slam.maps.pool, slam.maps.tables[:] = maps.pool.copy(), maps.tables[0]
    slam.maps.recount()
    slam.poses = poses0.copy()
    twins = slam._twins()
    assert twins.tolist() == [-1, 0, -1, 0, -1, 2]
    results = []
    for tw in (twins, np.full(n, -1)):
        p = poses0.copy()
        inc, failed = propagate_particles(slam.maps.tables, slam.maps.pool, p, delta, var, pts,
                                          kx[0], kx[1], kx[2], kx[3], kx[2] * 1.42, kx[4],
                                          kx[5], kx[6], 0.05, math.radians(3.0), 3, 0.1 * len(pts),
                                          kx[2], math.radians(0.5), z1, z2, tw)
        results.append((p, inc, failed))
    assert all(np.array_equal(a, b) for a, b in zip(results[0][:2], results[1][:2]))
    hits, misses = scan_to_points(make_sequence(np.random.default_rng(0), laps=0.3)[3][18],
                                  30.0, 3.0)
    rays = np.vstack([hits, misses])
    is_hit = np.r_[np.ones(len(hits), bool), np.zeros(len(misses), bool)]
    dense = []
    for tw in (twins, None):
        m = TiledMaps(n, maps.ny, maps.nx)
        m.pool, m.tables[:] = maps.pool.copy(), maps.tables[0]
        m.recount()
        m.insert_all(poses0, rays, is_hit, kx[:2], kx[2], 847, -405, -1992, 3476, twins=tw)
        dense.append([m.dense(k) for k in range(n)])
        assert m.refcount.sum() == (m.tables >= 0).sum()
    assert all(np.array_equal(a, b) for a, b in zip(*dense))


def test_probability_cache_equals_the_exp_of_the_log_odds() -> None:
    """The submap keeps ``occupancy_probability(log_odds)`` in step through inserts, growth and
    cropping: the matcher's window is the one the exp of the window would give, bit for bit."""
    from eeslam.slam.probability_grid import ProbabilityGrid, occupancy_probability
    from eeslam.slam.scan_points import transform_points

    _, truth, _, scans = make_sequence(np.random.default_rng(4), laps=0.5)
    g = ProbabilityGrid(0.05, truth[0, :2], 1.0, 0.55, 0.45)
    for p, s in zip(truth[::3], scans[::3]):
        h, m = scan_to_points(s, 30.0, 5.0)
        g.insert(p[:2], transform_points(p, np.vstack([h, m])),
                 np.r_[np.ones(len(h), bool), np.zeros(len(m), bool)])
        assert np.array_equal(g.prob, occupancy_probability(g.log_odds))
    lo, hi = truth[5, :2] - 2.0, truth[5, :2] + 1.5
    p, known, _ = g.window_known(lo, hi)
    c0 = int(np.floor((lo[0] - g.origin_xy[0]) / 0.05))
    r0 = int(np.floor((lo[1] - g.origin_xy[1]) / 0.05))
    want = occupancy_probability(g.log_odds[r0:r0 + p.shape[0], c0:c0 + p.shape[1]])
    assert p.dtype == np.float32 and np.array_equal(p, want)
    g.crop()
    assert np.array_equal(g.prob, occupancy_probability(g.log_odds))


def _smear_reference(prob: np.ndarray, known: np.ndarray, unknown: float, sigma_cells: float
                     ) -> np.ndarray:
    """Every offset within ``2σ`` at once: the occupied cells' ``p · exp(-|d|² / 2σ²)``."""
    base = np.where(known, prob, unknown).astype(np.float64)
    occ = np.where(base > 0.5, base, 0.0)
    r = max(1, math.ceil(2 * sigma_cells))
    ny, nx = base.shape
    padded = np.pad(occ, r)
    out = base.copy()
    for dy in range(-r, r + 1):
        for dx in range(-r, r + 1):
            w = math.exp(-(dx * dx + dy * dy) / (2 * sigma_cells**2))
            out = np.maximum(out, w * padded[r + dy:r + dy + ny, r + dx:r + dx + nx])
    return out


def test_smeared_grid_equals_the_two_dimensional_maximum() -> None:
    rng = np.random.default_rng(4)
    prob = (0.2 + 0.25 * rng.random((60, 70))).astype(np.float32)
    walls = rng.random(prob.shape) < 0.05
    prob[walls] = (0.55 + 0.4 * rng.random(int(walls.sum()))).astype(np.float32)
    known = rng.random(prob.shape) > 0.3
    for sigma_m in (0.02, 0.05, 0.13):
        got = smear_grid(prob, known, 0.12, sigma_m, 0.05)
        assert np.allclose(got, _smear_reference(prob, known, 0.12, sigma_m / 0.05), atol=1e-6)
    plain = smear_grid(prob, known, 0.12, 0.0, 0.05)
    assert np.array_equal(plain, np.where(known, prob, np.float32(0.12)))
    # a free cell beside a wall rises only as far as the wall's weighted value
    one = np.full((9, 9), 0.3, np.float32)
    one[4, 4] = 0.9
    got = smear_grid(one, np.ones_like(one, bool), 0.12, 0.05, 0.05)
    assert got[4, 5] == np.float32(0.9 * math.exp(-0.5)) and got[4, 8] == np.float32(0.3)
