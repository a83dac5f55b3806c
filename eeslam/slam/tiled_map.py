"""Copy-on-write tiled log-odds maps for a particle filter (per-particle maps, shared storage).

Every particle's map is a table ``(n_tile_rows, n_tile_cols)`` of indices into one shared pool of
``tile × tile`` int16 log-odds tiles (``UNKNOWN`` = never observed; ``-1`` index = tile never
touched). Resampling copies only the small tables; a tile is shared by every particle whose
table points at it (``refcount > 1``) and is copied the first time one of them writes to it.
Memory therefore grows with the *differences* between particle maps, not with ``N ×`` map size
— the role of GMapping's reference-counted shared map patches (Grisetti et al. 2007, §V).

Log-odds are stored as ``int16`` in units of ``1 / LOGODDS_SCALE``.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from eeslam.slam.grid_update import log_odds_update, scan_cells, scan_cells_nb

UNKNOWN = np.int16(-32768)
LOGODDS_SCALE = 1000.0


@nb.njit(cache=True)
def tile_shift(tile):  # type: ignore[no-untyped-def]  # pragma: no cover - numba
    """``log2(tile)`` for a power-of-two tile side (cell -> tile by a shift, not a division)."""
    shift = 0
    while (1 << shift) < tile:
        shift += 1
    return shift


@nb.njit(cache=True, inline="always")
def get_cell(table, pool, shift, r, c):  # type: ignore[no-untyped-def]  # pragma: no cover
    """Log-odds (int) of cell ``(r, c)``, or ``UNKNOWN``; out of the grid is unknown.
    ``shift = log2(tile)`` (:func:`tile_shift`): this lookup is the particle filter's hot path."""
    if r < 0 or c < 0:
        return -32768
    tr = r >> shift
    tc = c >> shift
    if tr >= table.shape[0] or tc >= table.shape[1]:
        return -32768
    t = table[tr, tc]
    if t < 0:
        return -32768
    m = (1 << shift) - 1
    return pool[t, r & m, c & m]


@nb.njit(cache=True)
def apply_cells(table, pool, refcount, free_stack, free_n, tstamp, sid, cells, n_hit, nx,
                l_hit, l_miss, l_min, l_max):  # pragma: no cover
    """Apply one scan's cells (:func:`eeslam.slam.grid_update.scan_cells`: flat indices, the
    first ``n_hit`` hits) to one particle's map with the one update rule, copying a tile on
    its first write when it is shared or new (copy-on-write). Returns the number of tiles
    copied, or ``-needed`` when the pool's free list is too short (nothing is written then;
    grow the pool and call again)."""
    shift = tile_shift(pool.shape[1])  # cells are >= 0: tile by a shift, offset by a mask
    mask = (1 << shift) - 1
    m = cells.shape[0]
    rows = np.empty(m, dtype=np.int64)
    cols = np.empty(m, dtype=np.int64)
    inv_nx = 1.0 / nx
    need = 0  # phase 1: row and column of each cell; tiles that need a fresh or private copy
    for j in range(m):
        # row = cells[j] // nx without an integer division: (i + 0.5) / nx lies at least
        # 0.5 / nx from an integer, far beyond the rounding of the product
        r = int((cells[j] + 0.5) * inv_nx)
        c = cells[j] - r * nx
        rows[j] = r
        cols[j] = c
        tr, tc = r >> shift, c >> shift
        if tstamp[tr, tc] == sid:
            continue
        tstamp[tr, tc] = sid
        t = table[tr, tc]
        if t < 0 or refcount[t] > 1:
            need += 1
    if need > free_n[0]:
        return -need
    used = 0
    last_tr, last_tc, t = -1, -1, -1
    for j in range(m):
        r = rows[j]
        c = cols[j]
        tr, tc = r >> shift, c >> shift
        if tr != last_tr or tc != last_tc:  # consecutive cells of a ray share their tile
            last_tr, last_tc = tr, tc
            t = table[tr, tc]
            if t < 0 or refcount[t] > 1:
                free_n[0] -= 1
                nt = free_stack[free_n[0]]
                if t < 0:
                    pool[nt] = -32768
                else:
                    pool[nt] = pool[t]
                    refcount[t] -= 1
                refcount[nt] = 1
                table[tr, tc] = nt
                t = nt
                used += 1
        v = pool[t, r & mask, c & mask]
        base = 0 if v == -32768 else v
        pool[t, r & mask, c & mask] = log_odds_update(
            base, l_hit if j < n_hit else l_miss, l_min, l_max)
    return used


@nb.njit(cache=True)
def insert_particles(tables, pool, refcount, free_stack, free_n, stamp, tstamp, sid, poses, rays,
                     is_hit, ox, oy, res, k0, l_hit, l_miss, l_min, l_max):  # pragma: no cover
    """Insert robot-frame ``rays`` (m, 2) at each particle's pose ``poses[k]`` (map frame),
    particles ``k0, k0 + 1, ...``: the one map-update kernel, then :func:`apply_cells`.
    Returns ``(k, needed, sid)``: ``k = n`` when done, else the particle whose tiles did not
    fit (``needed`` free tiles; grow the pool and call again from ``k``)."""
    ny, nx = stamp.shape
    m = rays.shape[0]
    end_rc = np.empty((m, 2))
    origin_rc = np.empty(2)
    for k in range(k0, poses.shape[0]):
        c = math.cos(poses[k, 2])
        s = math.sin(poses[k, 2])
        origin_rc[0] = (poses[k, 1] - oy) / res
        origin_rc[1] = (poses[k, 0] - ox) / res
        for i in range(m):
            end_rc[i, 0] = (poses[k, 1] + s * rays[i, 0] + c * rays[i, 1] - oy) / res
            end_rc[i, 1] = (poses[k, 0] + c * rays[i, 0] - s * rays[i, 1] - ox) / res
        sid += 1
        cells, n_hit = scan_cells_nb(origin_rc, end_rc, is_hit, ny, nx, stamp, sid)
        sid += 1
        got = apply_cells(tables[k], pool, refcount, free_stack, free_n, tstamp, sid, cells,
                          n_hit, nx, l_hit, l_miss, l_min, l_max)
        if got < 0:
            return k, -got, sid
    return poses.shape[0], 0, sid


class TiledMaps:
    """The pool, free list and per-particle tables of ``n`` particle maps on one grid."""

    def __init__(self, n: int, ny: int, nx: int, tile: int = 32, capacity: int = 256) -> None:
        if tile < 1 or tile & (tile - 1):
            raise ValueError(f"tile side must be a power of two, got {tile}")
        self.ny, self.nx, self.tile = int(ny), int(nx), int(tile)
        self.tables = np.full((n, -(-ny // tile), -(-nx // tile)), -1, dtype=np.int32)
        self.pool = np.full((capacity, tile, tile), UNKNOWN, dtype=np.int16)
        self.refcount = np.zeros(capacity, dtype=np.int32)
        self.free_stack = np.arange(capacity - 1, -1, -1, dtype=np.int32)
        self.free_n = np.array([capacity], dtype=np.int64)
        self.stamp = np.full((ny, nx), -1, dtype=np.int32)
        self.tstamp = np.full(self.tables.shape[1:], -1, dtype=np.int32)
        self.sid = 0

    def _grow(self, extra: int) -> None:
        old = self.pool.shape[0]
        new = max(2 * old, old + extra + 16)
        pool = np.full((new, self.tile, self.tile), UNKNOWN, dtype=np.int16)
        pool[:old] = self.pool
        self.pool = pool
        self.refcount = np.r_[self.refcount, np.zeros(new - old, dtype=np.int32)]
        self._rebuild_free()

    def _rebuild_free(self) -> None:
        self.free_stack = np.flatnonzero(self.refcount == 0)[::-1].astype(np.int32)
        self.free_n = np.array([self.free_stack.size], dtype=np.int64)

    def insert(self, k: int, origin_rc: np.ndarray, end_rc: np.ndarray, is_hit: np.ndarray,
               l_hit: int, l_miss: int, l_min: int, l_max: int) -> None:
        """Insert rays into particle ``k``'s map (fractional cell coordinates ``(row, col)``)
        with the one map-update kernel (:mod:`eeslam.slam.grid_update`)."""
        self.sid += 1
        cells, n_hit = scan_cells(origin_rc, end_rc, is_hit, self.stamp, self.sid)
        while True:
            self.sid += 1  # a fresh id for the tile stamps of this attempt
            got = apply_cells(self.tables[k], self.pool, self.refcount, self.free_stack,
                              self.free_n, self.tstamp, self.sid, cells, n_hit, self.nx,
                              l_hit, l_miss, l_min, l_max)
            if got >= 0:
                return
            self._grow(-got)

    def insert_all(self, poses: np.ndarray, rays: np.ndarray, is_hit: np.ndarray,
                   origin_xy: tuple[float, float], resolution_m: float, l_hit: int, l_miss: int,
                   l_min: int, l_max: int, first: int = 0,
                   twins: np.ndarray | None = None) -> None:
        """Insert robot-frame ``rays`` (m, 2) into the maps of particles ``first, first + 1,
        ...`` at their poses ``poses`` (n, 3) (map frame; the grid's cell ``(0, 0)`` at
        ``origin_xy``). ``twins[k] = j < k`` (``first = 0`` only) says that particle ``k`` has
        the same pose and table as ``j``: ``k`` then gets ``j``'s updated table (shared
        tiles, the same cells and values as inserting it again), ``-1`` inserts."""
        tables = self.tables[first:first + poses.shape[0]]
        rays = np.ascontiguousarray(rays, dtype=np.float64)
        hit = np.asarray(is_hit, dtype=np.bool_)
        own = (np.arange(poses.shape[0]) if twins is None
               else np.flatnonzero(np.asarray(twins) < 0))
        sub_t = tables[own] if own.size < poses.shape[0] else tables
        sub_p = np.ascontiguousarray(poses[own])
        k = 0
        while k < own.size:
            k, need, self.sid = insert_particles(
                sub_t, self.pool, self.refcount, self.free_stack, self.free_n, self.stamp,
                self.tstamp, np.int64(self.sid), sub_p, rays, hit, float(origin_xy[0]),
                float(origin_xy[1]), float(resolution_m), k, l_hit, l_miss, l_min, l_max)
            self.sid = int(self.sid)
            if need:
                self._grow(need)
        if own.size < poses.shape[0]:
            assert twins is not None and first == 0
            tables[own] = sub_t
            for t in np.flatnonzero(np.asarray(twins) >= 0):
                tables[t] = tables[twins[t]]
            self.recount()

    def share_from(self, src: int) -> None:
        """Make every particle's map the (shared) map of particle ``src``."""
        self.tables[:] = self.tables[src][None]
        self.recount()

    def resample(self, idx: np.ndarray) -> None:
        """Particle ``k`` becomes a copy of old particle ``idx[k]`` (tables only)."""
        self.tables = self.tables[idx].copy()
        self.recount()

    def recount(self) -> None:
        t = self.tables[self.tables >= 0]
        self.refcount = np.bincount(t, minlength=self.pool.shape[0]).astype(np.int32)
        self._rebuild_free()

    def dense(self, k: int) -> np.ndarray:
        """Particle ``k``'s map as a dense int16 ``(ny, nx)`` array (``UNKNOWN`` unknown)."""
        tab = self.tables[k]
        tiles = np.where((tab >= 0)[..., None, None], self.pool[np.maximum(tab, 0)], UNKNOWN)
        nty, ntx = tab.shape
        full = tiles.transpose(0, 2, 1, 3).reshape(nty * self.tile, ntx * self.tile)
        return full[: self.ny, : self.nx]

    @property
    def tiles_in_use(self) -> int:
        return int((self.refcount > 0).sum())
