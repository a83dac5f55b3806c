"""The map as channels for the policy (issue #17): free, occupied, unknown, frontier, visited.

One float map with unknown = 0.5 (and outside the map 0.5 too) hid what a policy needs to leave
a mapped room: where the unknown space starts and where it has been. Here each layer is binary
on the SLAM map's geometry (``frontier``: a free cell 4-adjacent to an unknown one;
``visited``: the path so far). The local crop is robot-centred and heading-aligned like the
single-channel one; each crop cell is 1 when any map cell of the ``k × k`` block it covers is
set (``k = ceil(crop_res / res)``, from the crop cell's lower corner), so a one-cell wall is
never averaged or sampled away; outside the map every layer reads 0. The global view is the
whole map max-pooled to ``g × g`` square blocks (the same metres per block on both axes) plus
a layer that marks the robot's block, as Active Neural SLAM feeds its global policy. Compiled
with numba: the layers of every map cell are one bit grid (:func:`layer_bits`), which the env
keeps in step with its map by recomputing only the cells a scan changed (:class:`LayerBits`);
then one pass over the crop and one over the grid.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from eeslam.geometry import world_to_cell
from eeslam.types import GridSpec, Pose2D

LAYERS = ("free", "occupied", "unknown", "frontier", "visited")


def layer_ids(names: tuple[str, ...]) -> np.ndarray:
    """Indices into :data:`LAYERS` of ``names`` (``ValueError`` for an unknown name)."""
    bad = [n for n in names if n not in LAYERS]
    if bad:
        raise ValueError(f"unknown map layer {bad[0]!r}; known: {', '.join(LAYERS)}")
    return np.array([LAYERS.index(n) for n in names], dtype=np.int64)


@njit(cache=True)
def _bits(data, visited, row, col):  # type: ignore[no-untyped-def]
    """Bit ``l`` set when the cell is in layer ``l`` of :data:`LAYERS`."""
    d = data[row, col]
    if d == 0:
        b = 1
        ny, nx = data.shape
        if ((row > 0 and data[row - 1, col] == -1) or (row + 1 < ny and data[row + 1, col] == -1)
                or (col > 0 and data[row, col - 1] == -1)
                or (col + 1 < nx and data[row, col + 1] == -1)):
            b |= 8
    elif d == -1:
        b = 4
    elif d >= 50:
        b = 2
    else:
        b = 0
    if visited[row, col]:
        b |= 16
    return b


@njit(cache=True)
def _bits_region(data, visited, out, r0, r1, c0, c1):  # type: ignore[no-untyped-def]
    """``out[r, c] = _bits(...)`` for rows ``r0 <= r < r1`` and columns ``c0 <= c < c1``."""
    for r in range(r0, r1):
        for q in range(c0, c1):
            out[r, q] = _bits(data, visited, r, q)


@njit(cache=True)
def _sync_changes(data, visited, prev, prev_visited):  # type: ignore[no-untyped-def]
    """Bounding box ``(r0, r1, c0, c1)`` (half-open; empty: ``r0 >= r1``) of the cells where
    ``data`` or ``visited`` differ from the stored copies, which are brought up to date."""
    ny, nx = data.shape
    r0, r1, c0, c1 = ny, 0, nx, 0
    for r in range(ny):
        for q in range(nx):
            if data[r, q] != prev[r, q] or visited[r, q] != prev_visited[r, q]:
                prev[r, q] = data[r, q]
                prev_visited[r, q] = visited[r, q]
                r0, r1 = min(r0, r), max(r1, r + 1)
                c0, c1 = min(c0, q), max(c1, q + 1)
    return r0, r1, c0, c1


def layer_bits(data: np.ndarray, visited: np.ndarray) -> np.ndarray:
    """``(ny, nx)`` uint8: bit ``l`` of a cell is set when it is in layer ``l`` of
    :data:`LAYERS` (``data`` a ROS grid -1/0/100, ``visited`` the bool path grid)."""
    d = np.ascontiguousarray(data, dtype=np.int8)
    out = np.empty(d.shape, dtype=np.uint8)
    _bits_region(d, np.ascontiguousarray(visited, dtype=np.bool_), out, 0, d.shape[0], 0,
                 d.shape[1])
    return out


class LayerBits:
    """:func:`layer_bits` kept in step with a map that changes a little per scan (the env's
    state): each :meth:`update` finds the box of cells that changed since the last one and
    recomputes the bits there and one cell around it (a cell's frontier bit depends on its
    four neighbours), so the result always equals ``layer_bits(data, visited)`` while a scan
    that touches only the cells near the robot costs only those cells."""

    def __init__(self) -> None:
        self._data: np.ndarray | None = None
        self._visited: np.ndarray | None = None
        self._bits: np.ndarray | None = None

    def reset(self) -> None:
        self._data = self._visited = self._bits = None

    def update(self, data: np.ndarray, visited: np.ndarray) -> np.ndarray:
        """The bits grid of ``data`` / ``visited`` (owned by this object: do not modify)."""
        d = np.ascontiguousarray(data, dtype=np.int8)
        v = np.ascontiguousarray(visited, dtype=np.bool_)
        if self._bits is None or self._data is None or self._visited is None \
                or self._bits.shape != d.shape:
            self._data, self._visited, self._bits = d.copy(), v.copy(), layer_bits(d, v)
            return self._bits
        r0, r1, c0, c1 = _sync_changes(d, v, self._data, self._visited)
        if r0 < r1:
            ny, nx = d.shape
            _bits_region(d, v, self._bits, max(r0 - 1, 0), min(r1 + 1, ny), max(c0 - 1, 0),
                         min(c1 + 1, nx))
        return self._bits


@njit(cache=True)
def _expand(bits, ids, out, i, j):  # type: ignore[no-untyped-def]
    for li in range(ids.shape[0]):
        if bits & (1 << ids[li]):
            out[li, i, j] = 1.0


@njit(cache=True)
def _crop_layers(bits_grid, ids, origin_x, origin_y, res, x, y, yaw, cells, crop_res):  # type: ignore[no-untyped-def]
    ny, nx = bits_grid.shape
    out = np.zeros((ids.shape[0], cells, cells), dtype=np.float32)
    step = crop_res / res                       # crop cell side in map cells
    k = max(1, int(math.ceil(step - 1e-9)))
    lo = step / 2.0 - 1e-9                      # the block starts at the cell's lower edge
    c, s = math.cos(yaw) * step, math.sin(yaw) * step
    half = cells / 2.0
    gx, gy = (x - origin_x) / res, (y - origin_y) / res
    for i in range(cells):
        fx = i + 0.5 - half
        for j in range(cells):
            fy = j + 0.5 - half
            col0 = int(math.floor(gx + c * fx - s * fy - lo))
            row0 = int(math.floor(gy + s * fx + c * fy - lo))
            bits = 0
            for r in range(max(row0, 0), min(row0 + k, ny)):
                for q in range(max(col0, 0), min(col0 + k, nx)):
                    bits |= bits_grid[r, q]
            _expand(bits, ids, out, i, j)
    return out


@njit(cache=True)
def _pool_layers(bits_grid, ids, b, g):  # type: ignore[no-untyped-def]
    ny, nx = bits_grid.shape
    acc = np.zeros((g, g), dtype=np.int64)
    for r in range(ny):
        for q in range(nx):
            acc[r // b, q // b] |= bits_grid[r, q]
    out = np.zeros((ids.shape[0] + 1, g, g), dtype=np.float32)
    for i in range(g):
        for j in range(g):
            _expand(acc[i, j], ids, out, i, j)
    return out


def crop_layers(bits: np.ndarray, names: tuple[str, ...], spec: GridSpec, pose: Pose2D,
                cells: int, crop_res_m: float) -> np.ndarray:
    """Robot-centred, heading-aligned crops ``(L, cells, cells)`` float32 of the layers
    ``names`` of a map's :func:`layer_bits` grid ``bits``.

    Element ``[l, i, j]`` is centred on the point ``x_fwd = (i + 0.5 - C/2) res``, ``y_left =
    (j + 0.5 - C/2) res`` of ``pose`` (the layout of the single-channel crop).
    """
    return _crop_layers(  # type: ignore[no-any-return]
        np.ascontiguousarray(bits, dtype=np.uint8), layer_ids(names), float(spec.origin_x_m),
        float(spec.origin_y_m), float(spec.resolution_m), float(pose.x_m), float(pose.y_m),
        float(pose.yaw_rad), int(cells), float(crop_res_m))


def global_view(bits: np.ndarray, names: tuple[str, ...], spec: GridSpec, pose: Pose2D,
                g: int) -> np.ndarray:
    """``(L + 1, g, g)`` float32: each layer of a :func:`layer_bits` grid max-pooled over square
    blocks of ``ceil(max(nx, ny) / g)`` cells (blocks beyond the map read 0), then a layer that
    is 1 in the robot's block. Row = y, column = x (world-aligned)."""
    b = max(1, int(math.ceil(max(spec.nx, spec.ny) / g)))
    out = _pool_layers(np.ascontiguousarray(bits, dtype=np.uint8), layer_ids(names), b, int(g))
    row, col = (int(i[0]) // b for i in world_to_cell(spec, np.array([pose.x_m]),
                                                      np.array([pose.y_m])))
    if 0 <= row < g and 0 <= col < g:
        out[-1, row, col] = 1.0
    return out  # type: ignore[no-any-return]


def mark_visited(visited: np.ndarray, spec: GridSpec, pose: Pose2D, radius_cells: int = 1) -> None:
    """Set the cells within ``radius_cells`` (a square) of ``pose`` in the bool grid (in place)."""
    rows, cols = world_to_cell(spec, np.array([pose.x_m]), np.array([pose.y_m]))
    r, c = int(rows[0]), int(cols[0])
    r0, r1 = max(r - radius_cells, 0), min(r + radius_cells + 1, spec.ny)
    c0, c1 = max(c - radius_cells, 0), min(c + radius_cells + 1, spec.nx)
    if r1 > r0 and c1 > c0:
        visited[r0:r1, c0:c1] = True
