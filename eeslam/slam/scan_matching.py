"""Correlative scan matching and least-squares refinement (Hess et al., ICRA 2016, §V and §IV-C).

* :func:`precompute_pyramid` builds the max-pooled grids ``M_h`` of Eq. (14): cell value =
  maximum probability over the ``2^h × 2^h`` window ahead of it, so the score of a coarse
  candidate bounds the scores of all its children.
* :func:`branch_and_bound` is Algorithm 3 (depth-first branch and bound over ``(θ, x, y)``),
  returning the exact best pose of the brute-force search window at the finest level. With
  ``levels = 1`` it is the brute-force correlative matcher of Olson (2009), used as reference.
* :func:`refine_pose` solves Eq. (13) of the paper — minimise ``Σ (1 - M_smooth(T ξ h_k))²`` plus
  translation/rotation priors — by Gauss-Newton/Levenberg-Marquardt on a bilinearly
  interpolated probability grid.

Grid convention: ``prob[row, col]``, row = y. Points are given in metres in the grid frame
``(x, y)`` relative to ``origin_xy`` (lower-left corner of cell (0, 0)).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba as nb
import numpy as np


@dataclass(frozen=True)
class MatchResult:
    """A matched pose ``(x_m, y_m, yaw_rad)`` in the grid frame and its mean-probability score."""

    pose: np.ndarray
    score: float


def angular_step_rad(resolution_m: float, max_point_range_m: float) -> float:
    """Eq. (7) of the paper: the step that moves the farthest point by at most one cell."""
    d = max(max_point_range_m, resolution_m * 2.0)
    return float(math.acos(max(-1.0, 1.0 - resolution_m**2 / (2.0 * d * d))))


def quantise(p: np.ndarray | float) -> np.ndarray:
    """Probabilities to uint8 ``ceil(255 p)`` (rounding up keeps the pyramid an upper bound)."""
    return np.ceil(np.asarray(p, dtype=np.float64) * 255.0).clip(0, 255).astype(np.uint8)


@nb.njit(cache=True)
def _pyramid(prob, levels, fill, known, unknown_fill):  # pragma: no cover
    """:func:`precompute_pyramid` in one pass per level (no temporaries); with a ``known``
    mask of ``prob``'s shape, cells not known get ``unknown_fill`` (a ``(0, 0)`` mask: all
    known)."""
    pad = 2 ** (levels - 1)
    ny, nx = prob.shape
    out = np.empty((levels, ny + 2 * pad, nx + 2 * pad), dtype=np.uint8)
    base = out[0]
    base[:, :] = fill
    masked = known.shape[0] > 0
    for r in range(ny):
        for c in range(nx):
            if masked and not known[r, c]:
                base[r + pad, c + pad] = unknown_fill
                continue
            v = math.ceil(np.float64(prob[r, c]) * 255.0)
            base[r + pad, c + pad] = 0 if v < 0.0 else (255 if v > 255.0 else int(v))
    H, W = base.shape
    col = np.empty((H, W), dtype=np.uint8)
    for h in range(1, levels):
        w = 2 ** (h - 1)
        cur = out[h - 1]
        for r in range(H):  # max over rows r, r + w (branch-free inner loops vectorise)
            if r + w < H:
                for c in range(W):
                    col[r, c] = max(cur[r, c], cur[r + w, c])
            else:
                for c in range(W):
                    col[r, c] = cur[r, c]
        nxt = out[h]
        for r in range(H):  # then over columns c, c + w
            for c in range(W - w):
                nxt[r, c] = max(col[r, c], col[r, c + w])
            for c in range(max(0, W - w), W):
                nxt[r, c] = col[r, c]
    return out, pad


def precompute_pyramid(prob: np.ndarray, levels: int, p_min: float,
                       known: np.ndarray | None = None) -> tuple[np.ndarray, int]:
    """Max-pooled grids ``(levels, ny + 2 pad, nx + 2 pad)`` uint8 (``ceil(255 p)``) and ``pad``.

    Level ``h`` holds ``max(prob[r:r + 2^h, c:c + 2^h])`` (padded with ``p_min``). With a
    ``known`` mask, the pyramid of ``np.where(known, prob, np.float32(p_min))`` (unknown cells
    at the float32 ``p_min``, as that array would hold them) without building that array.
    """
    mask = np.zeros((0, 0), dtype=np.bool_) if known is None else np.ascontiguousarray(known)
    out, pad = _pyramid(np.ascontiguousarray(prob), int(levels), np.uint8(quantise(p_min)),
                        mask, np.uint8(quantise(float(np.float32(p_min)))))
    return out, int(pad)


def smear_grid(prob: np.ndarray, known: np.ndarray, unknown: float, sigma_m: float,
               resolution_m: float) -> np.ndarray:
    """The matching grid with its walls smeared, as Karto's correlation grid is (slam_toolbox's
    ``correlation_search_space_smear_deviation``): every cell believed occupied (``p > 0.5``)
    spreads ``p · exp(-|d|² / 2σ²)`` to the cells within ``2σ``, and each cell keeps the larger
    of its own value and what reaches it (unknown cells at ``unknown`` first). A point that
    misses a thin wall by a cell or two then still scores: the search sees a basin where sparse
    scans leave one-cell lines. Returns a grid with every cell known; ``sigma_m ≤ 0``: ``prob``
    with unknown cells filled."""
    sig = sigma_m / resolution_m
    r = max(1, int(math.ceil(2.0 * sig))) if sigma_m > 0.0 else 0
    w = np.exp(-np.arange(-r, r + 1, dtype=np.float64) ** 2 / (2.0 * max(sig, 1e-9) ** 2))
    return _smear(np.ascontiguousarray(prob), np.ascontiguousarray(known), np.float32(unknown),
                  w.astype(np.float32))


@nb.njit(cache=True)
def _smear(prob, known, unknown, w):  # pragma: no cover
    """:func:`smear_grid`: the spread of the occupied cells as two 1-D max-product passes
    (the kernel is a product of 1-D factors, the values non-negative), each pushing only from
    cells whose value times the nearest weight can exceed the grid's minimum."""
    ny, nx = prob.shape
    r = (w.shape[0] - 1) // 2
    out = np.empty((ny, nx), dtype=np.float32)
    lo = unknown
    hi = unknown
    for i in range(ny):
        for j in range(nx):
            v = prob[i, j] if known[i, j] else unknown
            out[i, j] = v
            lo = min(lo, v)
            hi = max(hi, v)
    if r == 0 or hi * w[r + 1] <= lo:
        return out  # no spread can raise a cell (dense scans: σ far below a cell)
    w1 = w[r + 1]
    rows = np.zeros((ny, nx), dtype=np.float32)  # occupied cells spread along rows
    for i in range(ny):
        for j in range(nx):
            v = out[i, j]
            if v > 0.5 and v * w1 > lo:
                for k in range(max(0, j - r), min(nx, j + r + 1)):
                    u = v * w[k - j + r]
                    if u > rows[i, k]:
                        rows[i, k] = u
    for i in range(ny):
        for j in range(nx):
            v = rows[i, j]
            if v * w1 > lo:
                for k in range(max(0, i - r), min(ny, i + r + 1)):
                    u = v * w[k - i + r]
                    if u > out[k, j]:
                        out[k, j] = u
            elif v > out[i, j]:
                out[i, j] = v
    return out


@nb.njit(cache=True)
def _discretise(points_xy, cx, cy, thetas, origin_x, origin_y, res, pad):  # pragma: no cover
    n_rot = thetas.shape[0]
    n = points_xy.shape[0]
    out = np.empty((n_rot, n, 2), dtype=np.int64)
    for k in range(n_rot):
        c = math.cos(thetas[k])
        s = math.sin(thetas[k])
        for i in range(n):
            x = cx + c * points_xy[i, 0] - s * points_xy[i, 1]
            y = cy + s * points_xy[i, 0] + c * points_xy[i, 1]
            out[k, i, 0] = int(math.floor((y - origin_y) / res)) + pad
            out[k, i, 1] = int(math.floor((x - origin_x) / res)) + pad
    return out


@nb.njit(cache=True)
def _score(grid, pts, dr, dc, fill, need):  # pragma: no cover
    """Mean cell value of the shifted points; ``-1`` as soon as the mean cannot exceed
    ``need`` any more (values are at most 255), which prunes exactly."""
    ny, nx = grid.shape
    n = pts.shape[0]
    acc = 0.0
    stop = need * n
    for i in range(n):
        r = pts[i, 0] + dr
        c = pts[i, 1] + dc
        if r < 0 or c < 0 or r >= ny or c >= nx:
            acc += fill
        else:
            acc += grid[r, c]
        if acc + 255.0 * (n - 1 - i) <= stop:
            return -1.0
    return acc / n


@nb.njit(cache=True)
def _penalty(dr, dc, w, dth, res, w_t, w_r):  # pragma: no cover
    """``exp(-(w_t d + w_r |dθ|)²)`` with ``d`` (m) the smallest offset in the ``w``-cell block,
    at least 1e-300 (a strong prior must not underflow to 0: the bound divides by it)."""
    if w_t == 0.0 and w_r == 0.0:
        return 1.0
    er = 0 if dr <= 0 <= dr + w - 1 else min(abs(dr), abs(dr + w - 1))
    ec = 0 if dc <= 0 <= dc + w - 1 else min(abs(dc), abs(dc + w - 1))
    d = math.hypot(er, ec) * res
    return max(math.exp(-((d * w_t + abs(dth) * w_r) ** 2)), 1e-300)


@nb.njit(cache=True)
def _bnb(pyr, disc, bounds, min_score, fill, dths, res, w_t, w_r):  # pragma: no cover
    """``bounds[k] = (dr_min, dr_max, dc_min, dc_max)``: the cell offsets searched at rotation
    ``k`` (inclusive; empty when min > max)."""
    levels = pyr.shape[0]
    top = levels - 1
    step = 2**top
    n_rot = disc.shape[0]
    cap = 8 * levels + 16
    for k in range(n_rot):
        n_r = max(0, (bounds[k, 1] - bounds[k, 0]) // step + 1)
        n_c = max(0, (bounds[k, 3] - bounds[k, 2]) // step + 1)
        cap += n_r * n_c
    sk = np.empty(cap, dtype=np.int64)
    sr = np.empty(cap, dtype=np.int64)
    sc = np.empty(cap, dtype=np.int64)
    sh = np.empty(cap, dtype=np.int64)
    ss = np.empty(cap, dtype=np.float64)
    # top level candidates, pushed in ascending score order (best popped first)
    m = 0
    for k in range(n_rot):
        for dr in range(bounds[k, 0], bounds[k, 1] + 1, step):
            for dc in range(bounds[k, 2], bounds[k, 3] + 1, step):
                sk[m] = k
                sr[m] = dr
                sc[m] = dc
                sh[m] = top
                pen = _penalty(dr, dc, step, dths[k], res, w_t, w_r)
                sc_ = _score(pyr[top], disc[k], dr, dc, fill, min_score / pen)
                if sc_ < 0:
                    continue
                ss[m] = sc_ * pen
                m += 1
    order = np.argsort(ss[:m])
    sk[:m] = sk[:m][order]
    sr[:m] = sr[:m][order]
    sc[:m] = sc[:m][order]
    ss[:m] = ss[:m][order]
    best = min_score
    bk, br, bc = -1, 0, 0
    ck = np.empty(4, dtype=np.int64)
    cr = np.empty(4, dtype=np.int64)
    cc = np.empty(4, dtype=np.int64)
    cs = np.empty(4, dtype=np.float64)
    while m > 0:
        m -= 1
        if ss[m] <= best:
            continue
        k, r0, c0, h = sk[m], sr[m], sc[m], sh[m]
        if h == 0:
            best = ss[m]
            bk, br, bc = k, r0, c0
            continue
        half = 2 ** (h - 1)
        nc = 0
        for a in range(2):
            for b in range(2):
                dr = r0 + a * half
                dc = c0 + b * half
                if dr > bounds[k, 1] or dc > bounds[k, 3]:
                    continue
                pen = _penalty(dr, dc, half, dths[k], res, w_t, w_r)
                s = _score(pyr[h - 1], disc[k], dr, dc, fill, best / pen)
                if s < 0:
                    continue
                s *= pen
                if s > best:
                    ck[nc] = k
                    cr[nc] = dr
                    cc[nc] = dc
                    cs[nc] = s
                    nc += 1
        o = np.argsort(cs[:nc])
        for q in range(nc):
            j = o[q]
            sk[m] = ck[j]
            sr[m] = cr[j]
            sc[m] = cc[j]
            sh[m] = h - 1
            ss[m] = cs[j]
            m += 1
    return bk, br, bc, best


def branch_and_bound(
    pyramid: np.ndarray, pad: int, origin_xy: np.ndarray, resolution_m: float,
    points_xy: np.ndarray, initial_pose: np.ndarray, linear_window_m: float,
    angular_window_rad: float, min_score: float, p_min: float,
    translation_delta_cost_weight: float = 0.0, rotation_delta_cost_weight: float = 0.0,
    shrink_to_fit: bool = False,
) -> MatchResult | None:
    """Best pose within ``±linear_window_m`` / ``±angular_window_rad`` of ``initial_pose``.

    Parameters
    ----------
    pyramid, pad
        From :func:`precompute_pyramid` (use ``levels = 1`` for brute force). Scores are mean
        probabilities of the uint8-quantised grid (resolution 1/255).
    points_xy
        Scan points ``(n, 2)`` in the robot frame (m).
    initial_pose
        ``(3,)`` robot pose in the grid frame.

    translation_delta_cost_weight, rotation_delta_cost_weight
        Cartographer's real-time matcher prior: the score is multiplied by
        ``exp(-(w_t ‖Δt‖ + w_r |Δθ|)²)`` (1/m, 1/rad); the bound of a block uses its smallest
        offset, so the search stays exact. Zero for loop closure.
    shrink_to_fit
        Cartographer's ``SearchParameters::ShrinkToFit``: per rotation, search only the
        offsets that keep every point inside the (unpadded) grid.

    Returns
    -------
    The best pose and score, or ``None`` when no candidate scores above ``min_score``.
    """
    if points_xy.shape[0] == 0:
        return None
    rmax = float(np.max(np.hypot(points_xy[:, 0], points_xy[:, 1])))
    dth = angular_step_rad(resolution_m, rmax)
    n_half = int(math.ceil(angular_window_rad / dth))
    dths = dth * np.arange(-n_half, n_half + 1, dtype=np.float64)
    thetas = initial_pose[2] + dths
    disc = _discretise(points_xy.astype(np.float64), float(initial_pose[0]),
                       float(initial_pose[1]), thetas, float(origin_xy[0]), float(origin_xy[1]),
                       float(resolution_m), int(pad))
    wr = int(math.ceil(linear_window_m / resolution_m))
    bounds = np.tile(np.array([-wr, wr, -wr, wr], dtype=np.int64), (len(dths), 1))
    if shrink_to_fit:
        ny = pyramid.shape[1] - 2 * pad
        nx = pyramid.shape[2] - 2 * pad
        np.maximum(bounds[:, 0], pad - disc[:, :, 0].min(axis=1), out=bounds[:, 0])
        np.minimum(bounds[:, 1], pad + ny - 1 - disc[:, :, 0].max(axis=1), out=bounds[:, 1])
        np.maximum(bounds[:, 2], pad - disc[:, :, 1].min(axis=1), out=bounds[:, 2])
        np.minimum(bounds[:, 3], pad + nx - 1 - disc[:, :, 1].max(axis=1), out=bounds[:, 3])
    fill = float(quantise(p_min))
    k, dr, dc, best = _bnb(pyramid, disc, bounds, float(min_score) * 255.0, fill, dths,
                           float(resolution_m), float(translation_delta_cost_weight),
                           float(rotation_delta_cost_weight))
    if k < 0:
        return None
    best /= 255.0
    pose = np.array([initial_pose[0] + dc * resolution_m, initial_pose[1] + dr * resolution_m,
                     thetas[k]])
    return MatchResult(pose, float(best))


@nb.njit(cache=True)
def _bilinear(prob, fr, fc, fill):  # pragma: no cover
    ny, nx = prob.shape
    r0 = int(math.floor(fr))
    c0 = int(math.floor(fc))
    a = fr - r0
    b = fc - c0
    if r0 < 0 or c0 < 0 or r0 + 1 >= ny or c0 + 1 >= nx:
        return fill, 0.0, 0.0
    v00 = prob[r0, c0]
    v01 = prob[r0, c0 + 1]
    v10 = prob[r0 + 1, c0]
    v11 = prob[r0 + 1, c0 + 1]
    v = (1 - a) * ((1 - b) * v00 + b * v01) + a * ((1 - b) * v10 + b * v11)
    dv_dr = (1 - b) * (v10 - v00) + b * (v11 - v01)
    dv_dc = (1 - a) * (v01 - v00) + a * (v11 - v10)
    return v, dv_dr, dv_dc


@nb.njit(cache=True)
def refine_pose(prob, origin_xy, res, points_xy, init, prior, w_occ, w_trans, w_rot,
                iters, fill):  # pragma: no cover
    """Levenberg–Marquardt on ``Σ w_occ²(1 - P(T p_i))²/n + w_t²|t - t0|² + w_r²(θ - θ0)²``.

    ``prob`` (ny, nx) float32 probability grid; ``points_xy`` (n, 2) robot-frame points;
    ``init``/``prior`` (3,) poses in the grid frame. Returns the refined pose (3,).
    """
    x = init.copy()
    n = points_xy.shape[0]
    sw = w_occ / math.sqrt(max(n, 1))
    lam = 1e-3

    def cost_and_normal(x):
        H = np.zeros((3, 3))
        g = np.zeros(3)
        cost = 0.0
        c = math.cos(x[2])
        s = math.sin(x[2])
        for i in range(n):
            px, py = points_xy[i, 0], points_xy[i, 1]
            wx = x[0] + c * px - s * py
            wy = x[1] + s * px + c * py
            fr = (wy - origin_xy[1]) / res - 0.5
            fc = (wx - origin_xy[0]) / res - 0.5
            v, dvr, dvc = _bilinear(prob, fr, fc, fill)
            e = sw * (1.0 - v)
            dx = -sw * dvc / res
            dy = -sw * dvr / res
            dth = dx * (-s * px - c * py) + dy * (c * px - s * py)
            J = np.array([dx, dy, dth])
            cost += e * e
            for a in range(3):
                g[a] += J[a] * e
                for b in range(3):
                    H[a, b] += J[a] * J[b]
        et = x - prior
        et[2] = (et[2] + math.pi) % (2 * math.pi) - math.pi
        cost += w_trans**2 * (et[0] ** 2 + et[1] ** 2) + w_rot**2 * et[2] ** 2
        H[0, 0] += w_trans**2
        H[1, 1] += w_trans**2
        H[2, 2] += w_rot**2
        g[0] += w_trans**2 * et[0]
        g[1] += w_trans**2 * et[1]
        g[2] += w_rot**2 * et[2]
        return cost, H, g

    cost, H, g = cost_and_normal(x)
    for _ in range(iters):
        A = H + lam * np.diag(np.diag(H) + 1e-9)
        step = np.linalg.solve(A, -g)
        xn = x + step
        cn, Hn, gn = cost_and_normal(xn)
        if cn < cost:
            x, cost, H, g = xn, cn, Hn, gn
            lam *= 0.3
            if np.abs(step).max() < 1e-5:
                break
        else:
            lam *= 10.0
            if lam > 1e6:
                break
    return x
