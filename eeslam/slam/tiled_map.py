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

import numba as nb
import numpy as np

from eeslam.slam.grid_update import log_odds_update, scan_cells

UNKNOWN = np.int16(-32768)
LOGODDS_SCALE = 1000.0


@nb.njit(cache=True)
def get_cell(table, pool, r, c):  # pragma: no cover - numba
    """Log-odds (int) of cell ``(r, c)``, or ``UNKNOWN``; out of the grid is unknown."""
    T = pool.shape[1]
    tr = r // T
    tc = c // T
    if r < 0 or c < 0 or tr >= table.shape[0] or tc >= table.shape[1]:
        return -32768
    t = table[tr, tc]
    if t < 0:
        return -32768
    return pool[t, r - tr * T, c - tc * T]


@nb.njit(cache=True)
def apply_cells(table, pool, refcount, free_stack, free_n, tstamp, sid, cells, n_hit, nx,
                l_hit, l_miss, l_min, l_max):  # pragma: no cover
    """Apply one scan's cells (:func:`eeslam.slam.grid_update.scan_cells`: flat indices, the
    first ``n_hit`` hits) to one particle's map with the one update rule, copying a tile on
    its first write when it is shared or new (copy-on-write). Returns the number of tiles
    copied, or ``-needed`` when the pool's free list is too short (nothing is written then;
    grow the pool and call again)."""
    T = pool.shape[1]
    need = 0  # phase 1: tiles that need a fresh or private copy
    for j in range(cells.shape[0]):
        r = cells[j] // nx
        c = cells[j] - r * nx
        tr, tc = r // T, c // T
        if tstamp[tr, tc] == sid:
            continue
        tstamp[tr, tc] = sid
        t = table[tr, tc]
        if t < 0 or refcount[t] > 1:
            need += 1
    if need > free_n[0]:
        return -need
    used = 0
    for j in range(cells.shape[0]):
        r = cells[j] // nx
        c = cells[j] - r * nx
        tr, tc = r // T, c // T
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
        v = pool[t, r - tr * T, c - tc * T]
        base = 0 if v == -32768 else v
        pool[t, r - tr * T, c - tc * T] = log_odds_update(
            base, l_hit if j < n_hit else l_miss, l_min, l_max)
    return used


class TiledMaps:
    """The pool, free list and per-particle tables of ``n`` particle maps on one grid."""

    def __init__(self, n: int, ny: int, nx: int, tile: int = 32, capacity: int = 256) -> None:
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
