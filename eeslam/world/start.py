"""Start poses: check a given one, or choose one in reachable free space.

Clearance of a free cell is the Euclidean distance transform (distance from its centre to the
nearest occupied cell centre) minus half a cell, i.e. roughly the distance to the nearest wall
face. A start is valid when it lies inside the grid, on a free cell, with clearance at least
``clearance_m`` (the robot radius plus a margin).
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from eeslam.errors import EeslamInputError
from eeslam.geometry import cell_to_world, in_bounds, world_to_cell
from eeslam.types import GridSpec, Pose2D
from eeslam.world.fields import PathLike

_FOUR = ndimage.generate_binary_structure(2, 1)


def clearance_m(occupied: np.ndarray, spec: GridSpec) -> np.ndarray:
    """Float64 ``(ny, nx)`` clearance (m) of every cell; 0 on occupied cells."""
    if not occupied.any():
        return np.full(occupied.shape, np.inf)
    dist = ndimage.distance_transform_edt(~occupied) * spec.resolution_m
    return np.where(occupied, 0.0, np.maximum(dist - 0.5 * spec.resolution_m, 0.0))


def check_start(
    start: Pose2D, occupied: np.ndarray, spec: GridSpec, min_clearance_m: float, path: PathLike
) -> Pose2D:
    """Return ``start`` if it is a valid start pose, else raise an input error on ``start``."""
    inside = (
        spec.origin_x_m <= start.x_m < spec.origin_x_m + spec.width_m
        and spec.origin_y_m <= start.y_m < spec.origin_y_m + spec.height_m
    )
    row, col = world_to_cell(spec, np.array([start.x_m if inside else spec.origin_x_m]),
                             np.array([start.y_m if inside else spec.origin_y_m]))
    if not inside or not bool(in_bounds(spec, row, col)[0]):
        raise EeslamInputError(
            path, "start", f"({start.x_m:.3f}, {start.y_m:.3f}) m is outside the map "
            f"[{spec.origin_x_m:.3f}, {spec.origin_x_m + spec.width_m:.3f}] x "
            f"[{spec.origin_y_m:.3f}, {spec.origin_y_m + spec.height_m:.3f}] m",
        )
    if occupied[row[0], col[0]]:
        raise EeslamInputError(
            path, "start", f"({start.x_m:.3f}, {start.y_m:.3f}) m is inside a wall/obstacle"
        )
    clear = float(clearance_m(occupied, spec)[row[0], col[0]])
    if clear < min_clearance_m:
        raise EeslamInputError(
            path, "start", f"({start.x_m:.3f}, {start.y_m:.3f}) m is {clear:.3f} m from an "
            f"obstacle, closer than the required clearance {min_clearance_m:.3f} m",
        )
    return start


def reachable_region(candidates: np.ndarray) -> np.ndarray:
    """The largest 4-connected component of ``candidates`` not touching the grid border
    (enclosed space), or the largest one overall when every component touches the border."""
    labels, n = ndimage.label(candidates, structure=_FOUR)
    if n == 0:
        return np.zeros_like(candidates)
    sizes = np.bincount(labels.ravel(), minlength=n + 1)
    sizes[0] = 0
    border = np.unique(np.concatenate([labels[0], labels[-1], labels[:, 0], labels[:, -1]]))
    enclosed = sizes.copy()
    enclosed[border] = 0
    best = int(np.argmax(enclosed)) if enclosed.max() > 0 else int(np.argmax(sizes))
    return np.asarray(labels == best)


def start_cells(occupied: np.ndarray, spec: GridSpec, min_clearance_m: float,
                within: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """``(rows, cols)`` of the cells a start may be drawn from: clearance ``>= min_clearance_m``,
    in the :func:`reachable_region` of such cells, or (when given) inside the bool mask
    ``within`` instead of that region."""
    ok = clearance_m(occupied, spec) >= min_clearance_m
    region = reachable_region(ok) if within is None else ok & within
    rows, cols = np.nonzero(region)
    return rows, cols


def draw_start(spec: GridSpec, rows: np.ndarray, cols: np.ndarray,
               rng: np.random.Generator) -> Pose2D:
    """One of the cells ``(rows, cols)`` uniformly (its centre) with a yaw uniform in
    ``[-pi, pi)``; deterministic given ``rng``'s state."""
    k = int(rng.integers(rows.size))
    x, y = cell_to_world(spec, rows[k : k + 1], cols[k : k + 1])
    yaw = float(rng.uniform(-np.pi, np.pi))
    return Pose2D(float(x[0]), float(y[0]), yaw)


def choose_start(
    occupied: np.ndarray,
    spec: GridSpec,
    min_clearance_m: float,
    rng: np.random.Generator,
    path: PathLike = None,
) -> Pose2D:
    """A start pose drawn uniformly (cell centre, yaw in ``[-pi, pi)``) from the cells with
    clearance ``>= min_clearance_m`` in the :func:`reachable_region` of such cells.

    Deterministic given ``rng``'s state.
    """
    rows, cols = start_cells(occupied, spec, min_clearance_m)
    if rows.size == 0:
        raise EeslamInputError(
            path, "start", f"no free cell has the required clearance {min_clearance_m:.3f} m"
        )
    return draw_start(spec, rows, cols, rng)


def reachable_free_area_m2(occupied: np.ndarray, spec: GridSpec, start: Pose2D) -> float:
    """Area (m^2) of the free cells 4-connected to the start cell."""
    labels, _ = ndimage.label(~occupied, structure=_FOUR)
    row, col = world_to_cell(spec, np.array([start.x_m]), np.array([start.y_m]))
    count = int(np.count_nonzero(labels == labels[row[0], col[0]]))
    return count * spec.resolution_m**2
