"""Validation of values read from map, plan and config files.

Every function raises :class:`~eeslam.errors.EeslamInputError` naming the file and the field, so
that a malformed input never surfaces as a ``KeyError``/``TypeError`` deep in the code.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from eeslam.errors import EeslamInputError
from eeslam.types import Pose2D

#: Largest grid side (cells) any reader accepts; a 20000 x 20000 grid is already 400 M cells.
MAX_CELLS_PER_SIDE = 20000
#: Largest number of cells any reader accepts (50 M: 350 m x 350 m at 0.05 m).
MAX_CELLS_TOTAL = 50_000_000

PathLike = str | Path | None


def require_mapping(value: Any, path: PathLike, field: str) -> Mapping[str, Any]:
    """``value`` if it is a mapping (a JSON object / YAML mapping), else an input error."""
    if not isinstance(value, Mapping):
        raise EeslamInputError(path, field, f"expected a mapping, got {type(value).__name__}")
    return value


def require_key(doc: Mapping[str, Any], key: str, path: PathLike, prefix: str = "") -> Any:
    """``doc[key]``, or an input error naming the missing key."""
    if key not in doc or doc[key] is None:
        raise EeslamInputError(path, prefix + key, "required key is missing")
    return doc[key]


def as_float(
    value: Any,
    path: PathLike,
    field: str,
    *,
    positive: bool = False,
    lo: float | None = None,
    hi: float | None = None,
) -> float:
    """A finite float (optionally ``> 0`` or inside ``[lo, hi]``); bools and strings are refused."""
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise EeslamInputError(path, field, f"expected a number, got {value!r:.60}")
    try:
        out = float(value)
    except OverflowError:
        raise EeslamInputError(path, field, f"number too large: {value!r:.40}") from None
    if not math.isfinite(out):
        raise EeslamInputError(path, field, f"must be finite, got {out}")
    if positive and out <= 0.0:
        raise EeslamInputError(path, field, f"must be > 0, got {out}")
    if (lo is not None and out < lo) or (hi is not None and out > hi):
        raise EeslamInputError(path, field, f"must lie in [{lo}, {hi}], got {out}")
    return out


def as_int(value: Any, path: PathLike, field: str, *, lo: int, hi: int) -> int:
    """An integer in ``[lo, hi]`` (floats with an integral value are accepted)."""
    number = as_float(value, path, field)
    if number != int(number):
        raise EeslamInputError(path, field, f"expected an integer, got {number}")
    out = int(number)
    if not lo <= out <= hi:
        raise EeslamInputError(path, field, f"must lie in [{lo}, {hi}], got {out}")
    return out


def as_floats(value: Any, path: PathLike, field: str, n: int | None = None) -> list[float]:
    """A list of finite floats (of length ``n`` if given)."""
    if isinstance(value, str | bytes) or not isinstance(value, Sequence | np.ndarray):
        raise EeslamInputError(path, field, f"expected a list of numbers, got {value!r:.60}")
    if n is not None and len(value) != n:
        raise EeslamInputError(path, field, f"expected {n} numbers, got {len(value)}")
    return [as_float(v, path, f"{field}[{i}]") for i, v in enumerate(value)]


def as_points(value: Any, path: PathLike, field: str, min_count: int = 1) -> np.ndarray:
    """An ``(N, 2)`` float64 array of finite ``[x, y]`` points, ``N >= min_count``."""
    if isinstance(value, str | bytes) or not isinstance(value, Sequence):
        raise EeslamInputError(path, field, "expected a list of [x, y] points")
    if len(value) < min_count:
        raise EeslamInputError(path, field, f"expected at least {min_count} points")
    pts = [as_floats(p, path, f"{field}[{i}]", 2) for i, p in enumerate(value)]
    return np.asarray(pts, dtype=np.float64).reshape(-1, 2)


def as_pose(value: Any, path: PathLike, field: str) -> Pose2D:
    """A pose from ``[x_m, y_m, yaw_rad]`` (or ``[x_m, y_m]``, yaw 0) or a :class:`Pose2D`."""
    if isinstance(value, Pose2D):
        value = [value.x_m, value.y_m, value.yaw_rad]
    if isinstance(value, Sequence) and not isinstance(value, str | bytes) and len(value) == 2:
        value = [*value, 0.0]
    x, y, yaw = as_floats(value, path, field, 3)
    return Pose2D(x, y, yaw)


def check_grid_side(n: Any, path: PathLike, field: str) -> int:
    """A grid side length in cells: an integer in ``[1, MAX_CELLS_PER_SIDE]``."""
    return as_int(n, path, field, lo=1, hi=MAX_CELLS_PER_SIDE)


#: Smallest / largest world or SLAM map cell (m).
MIN_CELL_M, MAX_CELL_M = 0.01, 1.0
#: A world narrower than this (m) or with fewer cells per side cannot hold a robot's run.
MIN_WORLD_SIDE_M, MIN_WORLD_SIDE_CELLS = 1.0, 10


def check_world_spec(spec: Any, path: PathLike) -> None:
    """Refuse a world grid no run can mean anything in: a cell outside [:data:`MIN_CELL_M`,
    :data:`MAX_CELL_M`] m, a side under :data:`MIN_WORLD_SIDE_M` m or
    :data:`MIN_WORLD_SIDE_CELLS` cells (a 1 x 1 map), or more cells than the readers accept."""
    res = float(spec.resolution_m)
    if not (math.isfinite(res) and MIN_CELL_M <= res <= MAX_CELL_M):
        raise EeslamInputError(path, "resolution", f"got {res:g} m; allowed: a cell of "
                               f"[{MIN_CELL_M:g}, {MAX_CELL_M:g}] m")
    if min(spec.width_m, spec.height_m) < MIN_WORLD_SIDE_M or \
            min(spec.nx, spec.ny) < MIN_WORLD_SIDE_CELLS:
        raise EeslamInputError(path, "dimensions", f"{spec.nx} x {spec.ny} cells "
                               f"({spec.width_m:g} x {spec.height_m:g} m); allowed: at least "
                               f"{MIN_WORLD_SIDE_CELLS} cells and {MIN_WORLD_SIDE_M:g} m a side")
    check_grid_size(spec.nx, spec.ny, path)


def check_grid_size(nx: int, ny: int, path: PathLike, field: str = "dimensions") -> None:
    """Refuse grids with more than :data:`MAX_CELLS_TOTAL` cells."""
    if nx * ny > MAX_CELLS_TOTAL:
        raise EeslamInputError(
            path, field, f"{nx} x {ny} cells exceeds the limit of {MAX_CELLS_TOTAL} cells"
        )
