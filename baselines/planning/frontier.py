"""Frontier detection and ranking as ``explore_lite`` (Hörner 2016, ``frontier_search.cpp``).

* A frontier cell is an unknown cell with a free 4-neighbour.
* The search starts from the free cell nearest to the robot and walks the free space
  (4-connected, explore_lite's ``nhood4``); a frontier is an 8-connected group of frontier
  cells (``nhood8``) touching that free space. We compute the same sets with connected-component
  labelling instead of a queue: the free component of the start cell, then the 8-connected
  components of the frontier mask that have a cell 4-adjacent to it.
* Groups shorter than ``min_frontier_size_m`` (cells × resolution) are dropped.
* the ranking is explore_lite's ``frontierCost`` exactly (:func:`frontier_cost`):
  ``potential_scale * min_distance_m * resolution - gain_scale * size_cells * resolution``, with
  ``min_distance_m`` the Euclidean distance (m) from the robot to the group's nearest cell. The
  distance is already in metres and is multiplied by the resolution once more, so the frontier
  size dominates (docs/ASSUMPTIONS.md, "FD = explore_lite + move_base").

Grids follow :mod:`eeslam.types` (row = y, ROS -1/0/100).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from eeslam.geometry import cell_to_world, world_to_cell
from eeslam.types import UNKNOWN, GridSpec

from .costmap import free_component, known_free, nearest_cell

_EIGHT = ndimage.generate_binary_structure(2, 2)


@dataclass(frozen=True)
class Frontier:
    """One frontier: its cells ``(K, 2)`` as ``(row, col)``, size, centroid and ranking cost."""

    cells: np.ndarray
    size: int
    size_m: float
    centroid_xy_m: tuple[float, float]
    nearest_xy_m: tuple[float, float]
    min_distance_m: float
    cost: float


def frontier_mask(occupancy: np.ndarray) -> np.ndarray:
    """Bool ``(ny, nx)``: unknown cells with at least one free 4-neighbour.

    >>> g = np.array([[0, 0, -1], [0, 100, -1], [-1, -1, -1]], dtype=np.int8)
    >>> frontier_mask(g).astype(int)
    array([[0, 0, 1],
           [0, 0, 0],
           [1, 0, 0]])
    """
    occ = np.asarray(occupancy)
    return np.asarray((occ == UNKNOWN) & dilate4(known_free(occ)))


def dilate4(mask: np.ndarray) -> np.ndarray:
    """Binary dilation of a bool ``(ny, nx)`` mask by the 4-neighbourhood (array shifts)."""
    out = mask.copy()
    out[1:, :] |= mask[:-1, :]
    out[:-1, :] |= mask[1:, :]
    out[:, 1:] |= mask[:, :-1]
    out[:, :-1] |= mask[:, 1:]
    return out


def frontier_cost(min_distance_m: float, size_cells: int, resolution_m: float,
                  potential_scale: float = 3.0, gain_scale: float = 1.0) -> float:
    """explore_lite's ``FrontierSearch::frontierCost`` (``frontier_search.cpp``).

    >>> round(frontier_cost(2.0, 20, 0.05), 6)  # 3 * 2.0 * 0.05 - 1 * 20 * 0.05
    -0.7
    """
    return (potential_scale * min_distance_m * resolution_m
            - gain_scale * size_cells * resolution_m)


def find_frontiers(
    occupancy: np.ndarray,
    spec: GridSpec,
    robot_xy_m: tuple[float, float],
    potential_scale: float = 3.0,
    gain_scale: float = 1.0,
    min_frontier_size_m: float = 0.75,
) -> list[Frontier]:
    """All frontiers reachable through free space from the robot, cheapest first.

    Parameters
    ----------
    occupancy
        int8 ``(ny, nx)`` SLAM map (ROS convention) of geometry ``spec``.
    spec
        Grid geometry.
    robot_xy_m
        Robot position in the map frame (m).
    potential_scale, gain_scale, min_frontier_size_m
        explore_lite's parameters (launch-file defaults 3.0, 1.0, 0.75 m).

    Returns
    -------
    list of Frontier
        Sorted by increasing ``cost``; empty when there is no free cell or no frontier.
    """
    occ = np.asarray(occupancy)
    free = known_free(occ)
    r, c = world_to_cell(spec, np.array([robot_xy_m[0]]), np.array([robot_xy_m[1]]))
    start = nearest_cell(free, int(r[0]), int(c[0]))
    if start is None:
        return []
    reach = free_component(free, *start)
    fmask = frontier_mask(occ)
    labels, n = ndimage.label(fmask, structure=_EIGHT)
    if n == 0:
        return []
    touching = dilate4(reach) & fmask
    keep = np.zeros(n + 1, dtype=bool)
    keep[np.unique(labels[touching])] = True
    keep[0] = False
    rows, cols = np.nonzero(labels)
    lab = labels[rows, cols]
    sel = keep[lab]
    rows, cols, lab = rows[sel], cols[sel], lab[sel]
    if rows.size == 0:
        return []
    xs, ys = cell_to_world(spec, rows, cols)
    dist = np.hypot(xs - robot_xy_m[0], ys - robot_xy_m[1])
    res = spec.resolution_m
    out: list[Frontier] = []
    order = np.argsort(lab, kind="stable")
    rows, cols, lab, xs, ys, dist = (a[order] for a in (rows, cols, lab, xs, ys, dist))
    bounds = np.flatnonzero(np.diff(lab)) + 1
    for idx in np.split(np.arange(lab.size), bounds):
        size = int(idx.size)
        size_m = size * res
        if size_m < min_frontier_size_m:
            continue
        k = idx[int(np.argmin(dist[idx]))]
        out.append(
            Frontier(
                cells=np.stack([rows[idx], cols[idx]], axis=1),
                size=size,
                size_m=size_m,
                centroid_xy_m=(float(xs[idx].mean()), float(ys[idx].mean())),
                nearest_xy_m=(float(xs[k]), float(ys[k])),
                min_distance_m=float(dist[k]),
                cost=frontier_cost(float(dist[k]), size, res, potential_scale, gain_scale),
            )
        )
    out.sort(key=lambda f: f.cost)
    return out
