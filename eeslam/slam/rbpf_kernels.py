"""Numba kernels of the GMapping-style particle filter: scan score/likelihood on a tiled map,
hill-climbing scan matching and the improved (scan-matched Gaussian) proposal.

Score and likelihood follow GMapping's ``ScanMatcher::likelihoodAndScore`` (Grisetti et al.,
IEEE T-RO 23(1), 2007): for each beam end point, search a ``(2k+1)²`` cell kernel for a cell that
is occupied while the cell one step back along the beam is free; with ``d`` the distance to the
nearest such cell, the score adds ``exp(-d²/σ_s²)`` and the log-likelihood adds ``-d²/σ_l²``
(``-(k+1)² res² / σ_l²`` when nothing is found).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from eeslam.slam.tiled_map import get_cell, tile_shift


@nb.njit(cache=True)
def free_back_points(pts, free_back_m):  # type: ignore[no-untyped-def]  # pragma: no cover
    """The points ``free_back_m`` closer to the sensor along each beam (n, 2), where the free
    cell in front of an occupied one is looked for (a zero-range point stays at 0)."""
    back = np.zeros_like(pts)
    for i in range(pts.shape[0]):
        rng = math.hypot(pts[i, 0], pts[i, 1])
        if rng >= 1e-6:
            f = 1.0 - free_back_m / rng
            back[i, 0] = pts[i, 0] * f
            back[i, 1] = pts[i, 1] * f
    return back


@nb.njit(cache=True)
def score_and_likelihood(table, pool, pose, pts, back, ox, oy, res, kernel, occ_lo,
                         sigma_score_m, sigma_lik_m):  # pragma: no cover
    """``(score, log_likelihood)`` of robot-frame points ``pts`` (n, 2) at ``pose`` (3,);
    ``back`` = :func:`free_back_points` of ``pts``."""
    return _evaluate(table, pool, pose, pts, back, ox, oy, res, kernel, occ_lo, sigma_score_m,
                     sigma_lik_m, True, 0.0, -np.inf)


@nb.njit(cache=True)
def _evaluate(table, pool, pose, pts, back, ox, oy, res, kernel, occ_lo, sigma_score_m,
              sigma_lik_m, want_score, lp, beat):  # pragma: no cover
    """:func:`score_and_likelihood`; with ``want_score`` false the score is left at 0 (no
    ``exp`` per point: the proposal and the lattice search use the likelihood only) and the
    likelihood is the same to the last bit. Every term of the log-likelihood is <= 0 and
    rounding is monotone, so once ``lik + lp <= beat`` the full sum cannot exceed ``beat``
    either: the partial sum is returned then (``beat = -inf``: never)."""
    shift = tile_shift(pool.shape[1])
    mask = (1 << shift) - 1
    c = math.cos(pose[2])
    s = math.sin(pose[2])
    inv_res = 1.0 / res
    inv_s2 = 1.0 / sigma_score_m**2
    inv_l2 = 1.0 / sigma_lik_m**2
    score = 0.0
    lik = 0.0
    null = ((kernel + 1) * res) ** 2 * inv_l2
    for i in range(pts.shape[0]):
        if lik + lp <= beat:
            return score, lik
        px, py = pts[i, 0], pts[i, 1]
        if px == 0.0 and py == 0.0:
            continue
        bx, by = back[i, 0], back[i, 1]
        hx = pose[0] + c * px - s * py
        hy = pose[1] + s * px + c * py
        fx = pose[0] + c * bx - s * by
        fy = pose[1] + s * bx + c * by
        hr = int(math.floor((hy - oy) * inv_res))
        hc = int(math.floor((hx - ox) * inv_res))
        fr = int(math.floor((fy - oy) * inv_res))
        fc = int(math.floor((fx - ox) * inv_res))
        best = 1e18
        # the kernel inside one tile (most points): one table lookup, then direct reads
        tr = (hr - kernel) >> shift
        tc = (hc - kernel) >> shift
        one_tile = (hr - kernel >= 0 and hc - kernel >= 0 and tr == (hr + kernel) >> shift
                    and tc == (hc + kernel) >> shift and tr < table.shape[0]
                    and tc < table.shape[1])
        t = table[tr, tc] if one_tile else -1
        if one_tile and t < 0:
            lik -= null  # a never-touched tile: nothing occupied near this point
            continue
        for dr in range(-kernel, kernel + 1):
            for dc in range(-kernel, kernel + 1):
                if one_tile:
                    v = pool[t, (hr + dr) & mask, (hc + dc) & mask]
                else:
                    v = get_cell(table, pool, shift, hr + dr, hc + dc)
                if v == -32768 or v < occ_lo:
                    continue
                w = get_cell(table, pool, shift, fr + dr, fc + dc)
                if w == -32768 or w >= 0:
                    continue
                cx = ox + (hc + dc + 0.5) * res
                cy = oy + (hr + dr + 0.5) * res
                d2 = (cx - hx) ** 2 + (cy - hy) ** 2
                if d2 < best:
                    best = d2
        if best < 1e17:
            if want_score:
                score += math.exp(-best * inv_s2)
            lik -= best * inv_l2
        else:
            lik -= null
    return score, lik


@nb.njit(cache=True)
def hill_climb(table, pool, start, pts, back, ox, oy, res, kernel, occ_lo, sig_s,
               sig_l, step_lin_m, step_ang_rad, n_refinements):  # pragma: no cover
    """GMapping's ``optimize``: greedy moves of ``±step`` in x, y, θ; halve the steps when no
    move improves the score, ``n_refinements`` times. Returns ``(pose, score)``."""
    x = start.copy()
    best, _ = score_and_likelihood(table, pool, x, pts, back, ox, oy, res, kernel, occ_lo,
                                   sig_s, sig_l)
    lin = step_lin_m
    ang = step_ang_rad
    ref = 0
    undo = -1  # the move back to the pose just left (its score is below ``best``)
    prev = x.copy()
    while ref < n_refinements:
        improved = False
        cand = x.copy()
        chosen = -1
        for move in range(6):
            y = x.copy()
            if move == 0:
                y[0] += lin
            elif move == 1:
                y[0] -= lin
            elif move == 2:
                y[1] += lin
            elif move == 3:
                y[1] -= lin
            elif move == 4:
                y[2] += ang
            else:
                y[2] -= ang
            if move == undo and _same_pose(y, prev):
                continue  # scored before, lower than ``best``: it cannot be chosen
            sc, _ = score_and_likelihood(table, pool, y, pts, back, ox, oy, res, kernel,
                                         occ_lo, sig_s, sig_l)
            if sc > best:
                best = sc
                cand = y
                improved = True
                chosen = move
        if improved:
            prev = x
            x = cand
            undo = chosen ^ 1  # 0 <-> 1, 2 <-> 3, 4 <-> 5
        else:
            lin *= 0.5
            ang *= 0.5
            ref += 1
            undo = -1
    return x, best


@nb.njit(cache=True, inline="always")
def _same_pose(a, b):  # type: ignore[no-untyped-def]  # pragma: no cover
    """The same three floats, bit for bit (signed zeros told apart)."""
    for i in range(3):
        if a[i] != b[i] or math.copysign(1.0, a[i]) != math.copysign(1.0, b[i]):
            return False
    return True


@nb.njit(cache=True)
def gaussian_proposal(table, pool, mode, pred, motion_var, pts, back, ox, oy, res, kernel,
                      occ_lo, sig_s, sig_l, d_lin, d_ang):  # pragma: no cover
    """Grisetti et al. (2007) Eqs. (18)-(21): sample ``K = 27`` poses ``mode ± d`` in x, y, θ,
    weight each by ``p(z | x) p(x | x', u)`` and return ``(mean (3,), cov (3, 3), log η)``,
    ``η = Σ_k p(z | x_k) p(x_k | x', u)``."""
    K = 27
    xs = np.empty((K, 3))
    lw = np.empty(K)
    k = 0
    for a in range(-1, 2):
        for b in range(-1, 2):
            for e in range(-1, 2):
                x = mode.copy()
                x[0] += a * d_lin
                x[1] += b * d_lin
                x[2] += e * d_ang
                _, lik = _evaluate(table, pool, x, pts, back, ox, oy, res, kernel, occ_lo,
                                   sig_s, sig_l, False, 0.0, -np.inf)
                dth = (x[2] - pred[2] + math.pi) % (2 * math.pi) - math.pi
                lp = -0.5 * ((x[0] - pred[0]) ** 2 / motion_var[0]
                             + (x[1] - pred[1]) ** 2 / motion_var[1] + dth**2 / motion_var[2])
                xs[k] = x
                lw[k] = lik + lp
                k += 1
    m = lw.max()
    w = np.exp(lw - m)
    eta = w.sum()
    w /= eta
    mean = np.zeros(3)
    for k in range(K):
        mean += w[k] * xs[k]
    cov = np.zeros((3, 3))
    for k in range(K):
        d = xs[k] - mean
        cov += w[k] * np.outer(d, d)
    return mean, cov, m + math.log(eta)


@nb.njit(cache=True)
def _compose(a, b):  # type: ignore[no-untyped-def]  # pragma: no cover
    """SE(2) ``a ⊕ b`` of two (3,) poses, yaw wrapped to [-π, π)."""
    c = math.cos(a[2])
    s = math.sin(a[2])
    out = np.empty(3)
    out[0] = a[0] + c * b[0] - s * b[1]
    out[1] = a[1] + s * b[0] + c * b[1]
    out[2] = (a[2] + b[2] + math.pi) % (2.0 * math.pi) - math.pi
    return out


@nb.njit(cache=True)
def _cholesky3(a):  # type: ignore[no-untyped-def]  # pragma: no cover
    """Lower Cholesky factor of a symmetric positive semi-definite 3×3 matrix (a pivot that
    rounding makes negative is taken as 0: that direction gets no spread)."""
    low = np.zeros((3, 3))
    for i in range(3):
        for j in range(i + 1):
            acc = a[i, j]
            for k in range(j):
                acc -= low[i, k] * low[j, k]
            if i == j:
                low[i, i] = math.sqrt(acc) if acc > 0.0 else 0.0
            elif low[j, j] > 0.0:
                low[i, j] = acc / low[j, j]
    return low


@nb.njit(cache=True)
def propagate_particles(tables, pool, poses, delta, motion_var, pts, ox, oy, res, kernel,
                        free_back_m, occ_lo, sig_s, sig_l, step_lin_m, step_ang_rad,
                        n_refinements, min_score, d_lin, d_ang, z_proposal, z_motion,
                        twin):  # pragma: no cover
    """One filter step of every particle ``k`` (in place on ``poses``), as Grisetti et al.
    (2007) §IV: hill-climb from the odometry prediction to the likelihood's mode; if its score
    exceeds ``min_score``, draw from the Gaussian proposal around the mode (Eqs. 18-21) with
    the standard normals ``z_proposal[k]`` and return the log-weight increment ``log η``;
    otherwise draw from the motion model (σ = ``sqrt(motion_var)``, normals ``z_motion[k]``)
    and return the scan log-likelihood. ``twin[k] = j < k`` when particle ``j`` has the same
    pose and map (a resampled copy; ``-1`` otherwise): its match and proposal are taken, not
    recomputed (the same numbers), and only its own normals differ. Returns the increments
    ``(n,)`` and how many particles fell back to the motion model."""
    n = poses.shape[0]
    out = np.empty(n)
    n_failed = 0
    jitter = np.array([1e-8, 1e-8, 1e-10])
    back = free_back_points(pts, free_back_m)
    scores = np.empty(n)
    means = np.empty((n, 3))
    lows = np.empty((n, 3, 3))
    etas = np.empty(n)
    for k in range(n):
        j = twin[k]
        pred = _compose(poses[k], delta)
        mode = pred
        if j >= 0:
            sc = scores[j]
        else:
            mode, sc = hill_climb(tables[k], pool, pred, pts, back, ox, oy, res, kernel,
                                  occ_lo, sig_s, sig_l, step_lin_m, step_ang_rad, n_refinements)
        scores[k] = sc
        if sc > min_score:
            if j >= 0:
                means[k] = means[j]
                lows[k] = lows[j]
                etas[k] = etas[j]
            else:
                mean, cov, log_eta = gaussian_proposal(tables[k], pool, mode, pred, motion_var,
                                                       pts, back, ox, oy, res, kernel, occ_lo,
                                                       sig_s, sig_l, d_lin, d_ang)
                for i in range(3):
                    cov[i, i] += jitter[i]
                means[k] = mean
                lows[k] = _cholesky3(cov)
                etas[k] = log_eta
            mean, low, log_eta = means[k].copy(), lows[k].copy(), etas[k]
            new = mean + low @ z_proposal[k]
            poses[k, 0] = new[0]
            poses[k, 1] = new[1]
            poses[k, 2] = (new[2] + math.pi) % (2.0 * math.pi) - math.pi
            out[k] = log_eta
        else:
            noisy = delta + np.sqrt(motion_var) * z_motion[k]
            poses[k] = _compose(poses[k], noisy)
            _, lik = _evaluate(tables[k], pool, poses[k], pts, back, ox, oy, res, kernel,
                               occ_lo, sig_s, sig_l, False, 0.0, -np.inf)
            out[k] = lik
            n_failed += 1
    return out, n_failed


@nb.njit(cache=True)
def lattice_search(table, pool, center, motion_var, pts, back, ox, oy, res, kernel, occ_lo,
                   sig_s, sig_l, lin_window_m, lin_step_m, ang_window_rad,
                   ang_step_rad):  # pragma: no cover
    """Exhaustive correlative search for the mode of the proposal target ``p(z | x)
    p(x | x', u)`` (Grisetti et al. 2007, Eq. 9) on the lattice ``center + (i·lin_step,
    j·lin_step, k·ang_step)`` within ``±lin_window`` / ``±ang_window``: the scan
    log-likelihood plus the motion model's log-density (Gaussian, variances ``motion_var``,
    around the odometry prediction ``center``), so that where the scan does not constrain the
    pose (a corridor's axis) the odometry decides. Returns ``(pose (3,), objective)``."""
    nl = int(lin_window_m / lin_step_m + 1e-9) if lin_step_m > 0.0 else 0
    na = int(ang_window_rad / ang_step_rad + 1e-9) if ang_step_rad > 0.0 else 0
    best = center.copy()
    _, best_obj = _evaluate(table, pool, center, pts, back, ox, oy, res, kernel, occ_lo,
                            sig_s, sig_l, False, 0.0, -np.inf)
    y = center.copy()
    for ia in range(-na, na + 1):
        y[2] = center[2] + ia * ang_step_rad
        lp_a = -0.5 * (ia * ang_step_rad) ** 2 / motion_var[2]
        for ix in range(-nl, nl + 1):
            y[0] = center[0] + ix * lin_step_m
            for iy in range(-nl, nl + 1):
                if ia == 0 and ix == 0 and iy == 0:
                    continue
                y[1] = center[1] + iy * lin_step_m
                lp = lp_a - 0.5 * lin_step_m**2 * (ix * ix / motion_var[0]
                                                   + iy * iy / motion_var[1])
                if lp <= best_obj:  # the log-likelihood is <= 0: this node cannot win
                    continue
                _, lik = _evaluate(table, pool, y, pts, back, ox, oy, res, kernel, occ_lo,
                                   sig_s, sig_l, False, lp, best_obj)  # stops once beaten
                if lik + lp > best_obj:
                    best_obj = lik + lp
                    best[:] = y
    return best, best_obj
