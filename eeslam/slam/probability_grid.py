"""Hit/miss probability grids for Cartographer-style submaps (Hess et al., ICRA 2016, §IV).

A submap is an axis-aligned grid in the *local* SLAM frame that grows on demand. Each cell holds
the log-odds ``l = log(p / (1 - p))`` of being occupied; a scan updates every touched cell once:
hits by ``logit(p_hit)``, cells crossed by a ray by ``logit(p_miss)``, clamped to
``[logit(p_min), logit(p_max)]`` (Cartographer's ``odds(M_new) = clamp(odds(M_old)·odds(p))``).
Unknown cells are tracked with a ``known`` mask.
"""

from __future__ import annotations

import math

import numpy as np

from eeslam.slam.grid_update import logit, scan_cells, update_dense

GROW_SLACK_M = 2.0  #: a grid that must grow grows this much further on that side (amortised)


def insert_rays(lo: np.ndarray, stamp: np.ndarray, known: np.ndarray, sid: int,
                origin_rc: np.ndarray, end_rc: np.ndarray, is_hit: np.ndarray, l_hit: float,
                l_miss: float, l_min: float, l_max: float) -> np.ndarray:
    """Insert one scan into a log-odds grid with the one map-update kernel
    (:mod:`eeslam.slam.grid_update`): each cell updated at most once, hits win. Returns the
    flat indices of the updated cells.

    Parameters
    ----------
    lo, stamp, known
        ``(ny, nx)`` float32 log-odds, int32 last-scan id, bool known mask (modified in place).
    origin_rc
        Sensor position in fractional cell coordinates ``(row, col)``.
    end_rc, is_hit
        ``(n, 2)`` ray end points in fractional cells; ``is_hit`` marks real returns (the end
        cell gets a hit); other rays only clear space.
    """
    cells, n_hit = scan_cells(origin_rc, end_rc, is_hit, stamp, sid)
    update_dense(lo, cells, n_hit, l_hit, l_miss, l_min, l_max)
    np.put(known, cells, True)
    return cells


def occupancy_probability(log_odds: np.ndarray) -> np.ndarray:
    """``1 - 1 / (1 + exp(l))`` elementwise, in the dtype of ``log_odds`` (float32 here)."""
    return 1.0 - 1.0 / (1.0 + np.exp(log_odds))


class ProbabilityGrid:
    """A growable log-odds grid in a planar frame; cell ``(0, 0)`` lower-left at ``origin_xy``.

    Row = y, column = x (the harness convention of :mod:`eeslam.geometry`).
    """

    def __init__(self, resolution_m: float, center_xy: np.ndarray, half_size_m: float,
                 p_hit: float = 0.55, p_miss: float = 0.49, p_min: float = 0.12,
                 p_max: float = 0.97) -> None:
        self.resolution_m = float(resolution_m)
        n = int(math.ceil(2.0 * half_size_m / resolution_m))
        self.origin_xy = np.asarray(center_xy, dtype=np.float64) - half_size_m
        self.log_odds = np.zeros((n, n), dtype=np.float32)
        # occupancy_probability(log_odds), kept in step cell by cell as scans are inserted
        # (the matcher's window then needs no exp of its own)
        self.prob = occupancy_probability(self.log_odds)
        self.stamp = np.full((n, n), -1, dtype=np.int32)
        self.known = np.zeros((n, n), dtype=np.bool_)
        self.l_hit, self.l_miss = logit(p_hit), logit(p_miss)
        self.l_min, self.l_max = logit(p_min), logit(p_max)
        self.p_min = float(p_min)
        self.n_inserted = 0

    def to_cells(self, xy: np.ndarray) -> np.ndarray:
        """Fractional ``(row, col)`` of points ``xy`` (..., 2) in this grid's frame."""
        xy = np.asarray(xy, dtype=np.float64)
        return np.stack([(xy[..., 1] - self.origin_xy[1]) / self.resolution_m,
                         (xy[..., 0] - self.origin_xy[0]) / self.resolution_m], axis=-1)

    def _grow_to(self, xy: np.ndarray, margin_m: float) -> None:
        lo_xy = xy.min(axis=0) - margin_m
        hi_xy = xy.max(axis=0) + margin_m
        ny, nx = self.log_odds.shape
        res = self.resolution_m
        pad_c0 = max(0, int(math.ceil((self.origin_xy[0] - lo_xy[0]) / res)))
        pad_r0 = max(0, int(math.ceil((self.origin_xy[1] - lo_xy[1]) / res)))
        pad_c1 = max(0, int(math.ceil((hi_xy[0] - self.origin_xy[0]) / res)) - nx)
        pad_r1 = max(0, int(math.ceil((hi_xy[1] - self.origin_xy[1]) / res)) - ny)
        if pad_c0 == pad_r0 == pad_c1 == pad_r1 == 0:
            return
        # grow past what this scan needs, so that a moving robot pads every few metres rather
        # than at every scan (each pad copies the three arrays)
        slack = int(math.ceil(GROW_SLACK_M / res))
        pad_r0, pad_r1, pad_c0, pad_c1 = (p + slack if p > 0 else 0
                                          for p in (pad_r0, pad_r1, pad_c0, pad_c1))
        pad = ((pad_r0, pad_r1), (pad_c0, pad_c1))
        self.log_odds = np.pad(self.log_odds, pad)
        self.prob = np.pad(self.prob, pad, constant_values=0.5)  # = occupancy_probability(0)
        self.stamp = np.pad(self.stamp, pad, constant_values=-1)
        self.known = np.pad(self.known, pad)
        self.origin_xy = self.origin_xy - np.array([pad_c0, pad_r0]) * res

    def insert(self, sensor_xy: np.ndarray, end_xy: np.ndarray, is_hit: np.ndarray) -> None:
        """Insert rays from ``sensor_xy`` (2,) to ``end_xy`` (n, 2) (this grid's frame)."""
        if end_xy.shape[0] == 0:
            return
        self._grow_to(np.vstack([end_xy, sensor_xy[None]]), 4.0 * self.resolution_m)
        cells = insert_rays(self.log_odds, self.stamp, self.known, self.n_inserted,
                            self.to_cells(sensor_xy), self.to_cells(end_xy),
                            is_hit.astype(np.bool_), self.l_hit, self.l_miss, self.l_min,
                            self.l_max)
        self.prob.reshape(-1)[cells] = occupancy_probability(self.log_odds.reshape(-1)[cells])
        self.n_inserted += 1

    def probability(self) -> np.ndarray:
        """Occupancy probability (ny, nx) float32; unknown cells are ``p_min``."""
        p = 1.0 - 1.0 / (1.0 + np.exp(self.log_odds))
        return np.where(self.known, p, np.float32(self.p_min)).astype(np.float32)

    def window(self, xy_min: np.ndarray, xy_max: np.ndarray, unknown: float | None = None
               ) -> tuple[np.ndarray, np.ndarray]:
        """Probability (as :meth:`probability`; unknown cells ``unknown``, default ``p_min``)
        of the cells covering ``[xy_min, xy_max]`` (clipped to the grid) and the window's
        origin ``(x, y)``."""
        p, known, origin = self.window_known(xy_min, xy_max)
        p[~known] = np.float32(self.p_min if unknown is None else unknown)
        return p, origin

    def window_known(self, xy_min: np.ndarray, xy_max: np.ndarray, copy: bool = True
                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """As :meth:`window`, but the probability of every cell (unknown ones included, as
        their log-odds 0 gives) plus the known mask, so that callers can fill unknown cells
        with several values without recomputing the ``exp``. ``copy=False``: the
        probability is a read-only view of the grid's (valid until the next insert)."""
        ny, nx = self.log_odds.shape
        res = self.resolution_m
        c0 = int(np.clip(np.floor((xy_min[0] - self.origin_xy[0]) / res), 0, nx - 1))
        r0 = int(np.clip(np.floor((xy_min[1] - self.origin_xy[1]) / res), 0, ny - 1))
        c1 = int(np.clip(np.ceil((xy_max[0] - self.origin_xy[0]) / res) + 1, c0 + 1, nx))
        r1 = int(np.clip(np.ceil((xy_max[1] - self.origin_xy[1]) / res) + 1, r0 + 1, ny))
        p = self.prob[r0:r1, c0:c1]  # = occupancy_probability of the window (float32)
        if copy:
            p = p.copy()
        else:
            p = p.view()
            p.flags.writeable = False
        return p, self.known[r0:r1, c0:c1], self.origin_xy + np.array([c0, r0]) * res

    def known_fraction(self, xy: np.ndarray) -> float:
        """Fraction of points ``xy`` (n, 2) (grid frame) that fall in known cells."""
        if xy.shape[0] == 0:
            return 0.0
        rc = np.floor(self.to_cells(xy)).astype(np.int64)
        ny, nx = self.known.shape
        ok = (rc[:, 0] >= 0) & (rc[:, 0] < ny) & (rc[:, 1] >= 0) & (rc[:, 1] < nx)
        hit = np.zeros(xy.shape[0], dtype=bool)
        hit[ok] = self.known[rc[ok, 0], rc[ok, 1]]
        return float(hit.mean())

    def crop(self) -> None:
        """Shrink to the bounding box of known cells and drop the update stamps."""
        rows = np.flatnonzero(self.known.any(axis=1))
        cols = np.flatnonzero(self.known.any(axis=0))
        if rows.size == 0:
            return
        r0, r1, c0, c1 = rows[0], rows[-1] + 1, cols[0], cols[-1] + 1
        self.log_odds = np.ascontiguousarray(self.log_odds[r0:r1, c0:c1])
        self.prob = np.ascontiguousarray(self.prob[r0:r1, c0:c1])
        self.known = np.ascontiguousarray(self.known[r0:r1, c0:c1])
        self.stamp = np.zeros((0, 0), dtype=np.int32)  # finished: no more inserts
        self.origin_xy = self.origin_xy + np.array([c0, r0]) * self.resolution_m
