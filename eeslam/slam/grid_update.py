"""The one map-update kernel of every SLAM grid: which cells a scan updates, and how.

A scan is a sensor position and ray end points, both in fractional cell coordinates
``(row, col)`` of the grid being updated (row = y, column = x; cell ``(r, c)`` covers
``[r, r + 1) x [c, c + 1)``). :func:`scan_cells` decides the cells once for every storage:

* the cell holding a real return's end point is a **hit**;
* every cell a ray crosses *before* its end cell is a **miss** — an exact traversal
  (Amanatides & Woo, "A Fast Voxel Traversal Algorithm for Ray Tracing", Eurographics 1987),
  so no cell on the segment is skipped and none off it is touched;
* a cell is updated **at most once per scan** and hits win over misses (hits are listed first),
  as Cartographer's ``ProbabilityGridRangeDataInserter2D`` (Hess et al., ICRA 2016);
* cells outside ``[0, ny) x [0, nx)`` are left out.

The update rule is the log-odds one of Thrun, Burgard & Fox, *Probabilistic Robotics*, Table 9.1:
``l <- clamp(l + logit(p), l_min, l_max)`` with ``p = p_hit`` for hits and ``p_miss`` for misses
(:func:`log_odds_update`; an unknown cell starts at ``l = 0``). The storage is the caller's: the
oracle's dense grid (:mod:`eeslam.slam.mapping`), the growable submap grid
(:mod:`eeslam.slam.probability_grid`) and the particle filter's copy-on-write tiles
(:mod:`eeslam.slam.tiled_map`) each apply the same cell list with this rule.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np


def logit(p: float) -> float:
    """``log(p / (1 - p))``, the log-odds of probability ``p`` in (0, 1).

    >>> round(logit(0.5), 12), round(logit(0.7), 4)
    (0.0, 0.8473)
    """
    return math.log(p / (1.0 - p))


@nb.njit(cache=True, inline="always")
def log_odds_update(value, delta, l_min, l_max):  # type: ignore[no-untyped-def]  # pragma: no cover
    """The one update rule: ``clamp(value + delta, l_min, l_max)``."""
    return min(max(value + delta, l_min), l_max)


@nb.njit(cache=True, inline="always")
def _visit(r, c, ny, nx, stamp, sid, cells, m):  # type: ignore[no-untyped-def]  # pragma: no cover
    """Append flat cell ``(r, c)`` to ``cells[m:]`` unless out of the grid or already stamped."""
    if r < 0 or c < 0 or r >= ny or c >= nx:
        return m
    i = r * nx + c
    if stamp[i] == sid:
        return m
    stamp[i] = sid
    cells[m] = i
    return m + 1


@nb.njit(cache=True)
def _walk_misses(r0, c0, r1, c1, ny, nx, stamp, sid, cells, m):  # type: ignore[no-untyped-def]  # pragma: no cover
    """Amanatides-Woo from cell ``floor(r0, c0)`` up to, not including, cell ``floor(r1, c1)``.

    The number of row and column steps is fixed by the two end cells (a direction whose steps
    are used up is never stepped again), so rounding in the crossing parameters can only
    reorder the two steps at a corner, never leave the end cell off or walk past it.
    """
    ir = int(math.floor(r0))
    ic = int(math.floor(c0))
    er = int(math.floor(r1))
    ec = int(math.floor(c1))
    n_r = abs(er - ir)
    n_c = abs(ec - ic)
    dr = r1 - r0
    dc = c1 - c0
    sr = 1 if dr > 0.0 else -1
    sc = 1 if dc > 0.0 else -1
    tdr = abs(1.0 / dr) if n_r > 0 else np.inf
    tdc = abs(1.0 / dc) if n_c > 0 else np.inf
    tr = ((ir + 1.0 - r0) / dr if dr > 0.0 else (ir - r0) / dr) if n_r > 0 else np.inf
    tc = ((ic + 1.0 - c0) / dc if dc > 0.0 else (ic - c0) / dc) if n_c > 0 else np.inf
    n = n_r + n_c
    if 0 <= min(ir, er) and max(ir, er) < ny and 0 <= min(ic, ec) and max(ic, ec) < nx:
        # both end cells in the grid, so every cell between them is: step the flat index
        i = ir * nx + ic
        step_r = sr * nx
        for _ in range(n):
            if stamp[i] != sid:
                stamp[i] = sid
                cells[m] = i
                m += 1
            if tr < tc:
                i += step_r
                n_r -= 1
                tr = tr + tdr if n_r > 0 else np.inf
            else:
                i += sc
                n_c -= 1
                tc = tc + tdc if n_c > 0 else np.inf
        return m
    for _ in range(n):
        m = _visit(ir, ic, ny, nx, stamp, sid, cells, m)
        if tr < tc:
            ir += sr
            n_r -= 1
            tr = tr + tdr if n_r > 0 else np.inf
        else:
            ic += sc
            n_c -= 1
            tc = tc + tdc if n_c > 0 else np.inf
    return m


@nb.njit(cache=True)
def scan_cells_nb(origin_rc, end_rc, is_hit, ny, nx, stamp, sid):  # type: ignore[no-untyped-def]  # pragma: no cover
    """:func:`scan_cells` for numba callers (no argument checks)."""
    n = end_rc.shape[0]
    r0 = origin_rc[0]
    c0 = origin_rc[1]
    fr0 = math.floor(r0)
    fc0 = math.floor(c0)
    total = n
    for i in range(n):  # the walk's length is known in advance: |d row| + |d col| cells
        total += int(abs(math.floor(end_rc[i, 0]) - fr0) + abs(math.floor(end_rc[i, 1]) - fc0))
    cells = np.empty(total, dtype=np.int64)
    flat = stamp.ravel()
    m = 0
    for i in range(n):  # hits first: they win over misses of the same scan
        if is_hit[i]:
            m = _visit(int(math.floor(end_rc[i, 0])), int(math.floor(end_rc[i, 1])), ny, nx,
                       flat, sid, cells, m)
    n_hit = m
    for i in range(n):
        m = _walk_misses(r0, c0, end_rc[i, 0], end_rc[i, 1], ny, nx, flat, sid, cells, m)
    return cells[:m], n_hit


def scan_cells(origin_rc: np.ndarray, end_rc: np.ndarray, is_hit: np.ndarray, stamp: np.ndarray,
               sid: int) -> tuple[np.ndarray, int]:
    """The cells one scan updates, each once: ``(flat indices (m,) int64, n_hit)``.

    Parameters
    ----------
    origin_rc
        ``(2,)`` sensor position, fractional cells ``(row, col)``.
    end_rc
        ``(n, 2)`` ray end points, fractional cells ``(row, col)``.
    is_hit
        ``(n,)`` bool: the ray ends at a real return (its end cell is a hit); other rays only
        clear the cells before their end cell.
    stamp
        C-contiguous ``(ny, nx)`` int32 scratch of the grid, updated in place: the id of the last
        scan that touched each cell (this is what makes "at most once per scan" hold).
    sid
        The scan's id, different from every id already in ``stamp``.

    Returns
    -------
    cells, n_hit
        Flat indices ``row * nx + col`` into the ``(ny, nx)`` grid; the first ``n_hit`` are the
        hits, the rest the misses.

    >>> st = np.zeros((1, 6), dtype=np.int32)
    >>> cells, n_hit = scan_cells(np.array([0.5, 0.5]), np.array([[0.5, 4.5]]),
    ...                           np.array([True]), st, 1)
    >>> cells.tolist(), n_hit
    ([4, 0, 1, 2, 3], 1)
    """
    if not stamp.flags.c_contiguous or stamp.dtype != np.int32:
        raise ValueError("scan_cells: stamp must be a C-contiguous int32 array")
    ny, nx = stamp.shape
    cells, n_hit = scan_cells_nb(np.asarray(origin_rc, dtype=np.float64),
                               np.asarray(end_rc, dtype=np.float64).reshape(-1, 2),
                               np.asarray(is_hit, dtype=np.bool_), ny, nx, stamp, np.int32(sid))
    return cells, int(n_hit)


@nb.njit(cache=True)
def update_dense(log_odds, cells, n_hit, l_hit, l_miss, l_min, l_max):  # type: ignore[no-untyped-def]  # pragma: no cover
    """Apply :func:`log_odds_update` to ``cells`` of a dense C-contiguous float grid in place
    (hits ``l_hit``, misses ``l_miss``)."""
    flat = log_odds.ravel()
    for j in range(cells.shape[0]):
        i = cells[j]
        flat[i] = log_odds_update(flat[i], l_hit if j < n_hit else l_miss, l_min, l_max)
