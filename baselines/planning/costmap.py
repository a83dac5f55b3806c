"""Costmaps from occupancy grids: obstacle inflation as ROS ``costmap_2d``'s inflation layer.

A cell is *lethal* when it lies within ``lethal_radius_m`` of an obstacle (the robot's footprint
would touch it); between ``lethal_radius_m`` and ``inflation_radius_m`` the traversal cost decays
exponentially, so A* keeps paths in the middle of corridors (costmap_2d's
``cost = exp(-cost_scaling_factor * (d - inscribed_radius))``).

Grids follow :mod:`eeslam.types`: shape ``(ny, nx)``, row = y, ROS values -1/0/100.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from eeslam.geometry import in_bounds, world_to_cell
from eeslam.types import FREE, OCCUPIED, UNKNOWN, GridSpec

_FOUR = ndimage.generate_binary_structure(2, 1)


@dataclass(frozen=True)
class CostmapConfig:
    """Inflation parameters (metres).

    Attributes
    ----------
    lethal_radius_m
        Cells closer than this to an obstacle are not traversable (robot radius + clearance).
    inflation_radius_m
        Beyond this distance the extra cost is zero.
    cost_scaling
        Exponential decay rate (1/m) of the extra cost between the two radii.
    inflation_weight
        Extra cost per metre of path at the lethal boundary (a cell costs ``1 + weight * decay``).
    unknown_cost
        Cost multiplier of unknown cells (``inf`` forbids them).
    """

    lethal_radius_m: float = 0.17
    inflation_radius_m: float = 0.5
    cost_scaling: float = 8.0
    inflation_weight: float = 4.0
    unknown_cost: float = 2.0


def obstacle_distance_m(occupied: np.ndarray, resolution_m: float) -> np.ndarray:
    """Euclidean distance (m) from every cell centre to the nearest occupied cell centre.

    Parameters
    ----------
    occupied
        Bool ``(ny, nx)``.
    resolution_m
        Cell side (m).

    Returns
    -------
    np.ndarray
        float64 ``(ny, nx)``; ``inf`` everywhere when there is no obstacle.
    """
    if not occupied.any():
        return np.full(occupied.shape, np.inf)
    return np.asarray(ndimage.distance_transform_edt(~occupied), dtype=np.float64) * resolution_m


def cost_grid(
    occupancy: np.ndarray,
    resolution_m: float,
    cfg: CostmapConfig,
    unknown_is_obstacle: bool = False,
) -> np.ndarray:
    """Per-cell traversal cost multiplier for :func:`baselines.planning.astar.astar`.

    Parameters
    ----------
    occupancy
        int8 ``(ny, nx)`` in ROS convention (-1/0/100), or a bool obstacle mask.
    resolution_m
        Cell side (m).
    cfg
        Inflation parameters.
    unknown_is_obstacle
        Treat unknown cells as obstacles for the inflation (a conservative map).

    Returns
    -------
    np.ndarray
        float64 ``(ny, nx)``; ``inf`` marks lethal cells, free cells cost ``>= 1``.
    """
    occ = np.asarray(occupancy)
    if occ.dtype == np.bool_:
        obstacles = occ
        unknown = np.zeros(occ.shape, dtype=bool)
    else:
        obstacles = occ >= OCCUPIED // 2
        unknown = occ == UNKNOWN
        if unknown_is_obstacle:
            obstacles = obstacles | unknown
    dist = obstacle_distance_m(obstacles, resolution_m)
    decay = np.exp(-cfg.cost_scaling * np.maximum(dist - cfg.lethal_radius_m, 0.0))
    extra = np.where(dist < cfg.inflation_radius_m, cfg.inflation_weight * decay, 0.0)
    cost = 1.0 + extra
    cost = np.where(unknown, cost * cfg.unknown_cost, cost)
    cost[dist < cfg.lethal_radius_m] = np.inf
    return np.asarray(cost, dtype=np.float64)


def nearest_cell(mask: np.ndarray, row: int, col: int) -> tuple[int, int] | None:
    """The ``True`` cell of ``mask`` nearest (Euclidean) to ``(row, col)``, or ``None``."""
    if not mask.any():
        return None
    r0 = int(np.clip(row, 0, mask.shape[0] - 1))
    c0 = int(np.clip(col, 0, mask.shape[1] - 1))
    if mask[r0, c0]:
        return r0, c0
    rows, cols = np.nonzero(mask)
    k = int(np.argmin((rows - row) ** 2 + (cols - col) ** 2))
    return int(rows[k]), int(cols[k])


def passable_cell_near(cost: np.ndarray, spec: GridSpec, xy: tuple[float, float]
                       ) -> tuple[int, int] | None:
    """The passable (finite-cost) cell nearest to the robot at ``xy`` (it may stand inside the
    inflation), or ``None`` when ``xy`` is off the grid."""
    r, c = world_to_cell(spec, np.array([xy[0]]), np.array([xy[1]]))
    if not bool(in_bounds(spec, r, c)[0]):
        return None
    return nearest_cell(np.isfinite(cost), int(r[0]), int(c[0]))


def free_component(free: np.ndarray, row: int, col: int) -> np.ndarray:
    """Bool mask of the 4-connected component of ``free`` that contains ``(row, col)``."""
    labels, _ = ndimage.label(free, structure=_FOUR)
    lab = labels[row, col]
    if lab == 0:
        return np.zeros(free.shape, dtype=bool)
    return np.asarray(labels == lab)


def known_free(occupancy: np.ndarray) -> np.ndarray:
    """Bool mask of free cells of a ROS grid."""
    occ = np.asarray(occupancy)
    return np.asarray((occ >= FREE) & (occ < OCCUPIED // 2))
