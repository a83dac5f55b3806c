"""Which free cells a round robot can reach: the footprint test of generated plans.

The robot's centre may stand on a free cell whose clearance
(:func:`~eeslam.world.start.clearance_m`) is at least its radius ``r``, and moves between such
cells 4-connectedly from the start. A free cell is *reached by the footprint* when it lies
within ``r + resolution`` (centre to centre) of a reachable centre cell: the disc covers it up
to one cell of rasterisation, which is what a 90-degree wall corner leaves (the corner cell of
a room is ``~r (sqrt 2 - 1)`` outside any disc that fits in the corner). Only free cells
4-connected to the start count (the free border outside the outer walls is not part of the
building).
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from eeslam.geometry import world_to_cell
from eeslam.types import GridSpec, Pose2D
from eeslam.world.start import clearance_m

_FOUR = ndimage.generate_binary_structure(2, 1)


def _component(mask: np.ndarray, row: int, col: int) -> np.ndarray:
    labels, _ = ndimage.label(mask, structure=_FOUR)
    lab = labels[row, col]
    return np.zeros_like(mask) if lab == 0 else np.asarray(labels == lab)


def footprint_unreachable(
    occupied: np.ndarray,
    spec: GridSpec,
    start: Pose2D,
    robot_radius_m: float,
    clearance: np.ndarray | None = None,
) -> np.ndarray:
    """Bool ``(ny, nx)``: free cells of the start's free region that the footprint never covers.

    Parameters
    ----------
    occupied
        Bool ``(ny, nx)`` ground truth (row = y).
    spec
        Grid geometry.
    start
        Start pose (its cell must be free).
    robot_radius_m
        Footprint radius (m).
    clearance
        :func:`~eeslam.world.start.clearance_m` of ``occupied`` when the caller has it already.
    """
    r, c = world_to_cell(spec, np.array([start.x_m]), np.array([start.y_m]))
    row, col = int(r[0]), int(c[0])
    building = _component(~occupied, row, col)
    clear = clearance_m(occupied, spec) if clearance is None else clearance
    centres = _component(clear >= robot_radius_m, row, col)
    if not centres.any():
        return building
    reach_cells = robot_radius_m / spec.resolution_m + 1.0
    covered = ndimage.distance_transform_edt(~centres) <= reach_cells
    return np.asarray(building & ~covered)
