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
with numba: one pass over the crop, one over the map.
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
def _expand(bits, ids, out, i, j):  # type: ignore[no-untyped-def]
    for li in range(ids.shape[0]):
        if bits & (1 << ids[li]):
            out[li, i, j] = 1.0


@njit(cache=True)
def _crop_layers(data, visited, ids, origin_x, origin_y, res, x, y, yaw, cells, crop_res):  # type: ignore[no-untyped-def]
    ny, nx = data.shape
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
                    bits |= _bits(data, visited, r, q)
            _expand(bits, ids, out, i, j)
    return out


@njit(cache=True)
def _pool_layers(data, visited, ids, b, g):  # type: ignore[no-untyped-def]
    ny, nx = data.shape
    acc = np.zeros((g, g), dtype=np.int64)
    for r in range(ny):
        for q in range(nx):
            acc[r // b, q // b] |= _bits(data, visited, r, q)
    out = np.zeros((ids.shape[0] + 1, g, g), dtype=np.float32)
    for i in range(g):
        for j in range(g):
            _expand(acc[i, j], ids, out, i, j)
    return out


def crop_layers(data: np.ndarray, visited: np.ndarray, names: tuple[str, ...], spec: GridSpec,
                pose: Pose2D, cells: int, crop_res_m: float) -> np.ndarray:
    """Robot-centred, heading-aligned crops ``(L, cells, cells)`` float32 of the layers
    ``names`` of a ROS grid ``data`` (and the bool grid ``visited``, same shape).

    Element ``[l, i, j]`` is centred on the point ``x_fwd = (i + 0.5 - C/2) res``, ``y_left =
    (j + 0.5 - C/2) res`` of ``pose`` (the layout of the single-channel crop).
    """
    return _crop_layers(  # type: ignore[no-any-return]
        np.ascontiguousarray(data, dtype=np.int8), np.ascontiguousarray(visited, dtype=np.bool_),
        layer_ids(names), float(spec.origin_x_m), float(spec.origin_y_m),
        float(spec.resolution_m), float(pose.x_m), float(pose.y_m), float(pose.yaw_rad),
        int(cells), float(crop_res_m))


def global_view(data: np.ndarray, visited: np.ndarray, names: tuple[str, ...], spec: GridSpec,
                pose: Pose2D, g: int) -> np.ndarray:
    """``(L + 1, g, g)`` float32: each layer max-pooled over square blocks of
    ``ceil(max(nx, ny) / g)`` cells (blocks beyond the map read 0), then a layer that is 1 in the
    robot's block. Row = y, column = x (world-aligned)."""
    b = max(1, int(math.ceil(max(spec.nx, spec.ny) / g)))
    out = _pool_layers(np.ascontiguousarray(data, dtype=np.int8),
                       np.ascontiguousarray(visited, dtype=np.bool_), layer_ids(names), b, int(g))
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
