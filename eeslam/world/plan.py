"""Our own floor-plan JSON format (the paper's Env-1/2/3 live in ``eeslam/world/plans/``).

Format (all lengths in metres, angles in radians, world frame, x along the length)::

    {
      "name": "env1",
      "description": "free text",
      "length_m": 5.5, "width_m": 4.0,          # interior of the outer walls: [0, L] x [0, W]
      "area_m2": 22.0,                          # length x width as printed in the paper
      "outer_wall_thickness_m": 0.15,           # the outer walls lie outside the interior
      "inner_wall_thickness_m": 0.10,
      "walls": [[[x, y], [x, y], ...], ...],    # inner-wall centre polylines (flat ends,
                                                #   mitred corners), thickness inner_wall_...
      "boxes": [{"center_m": [x, y], "size_m": [sx, sy], "yaw_rad": 0.0}],
      "circles": [{"center_m": [x, y], "radius_m": r}],
      "start": [x, y, yaw]
    }

Doorways are gaps between wall polylines; their width is the clear distance between the ends.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import shapely
from shapely import affinity
from shapely.geometry.base import BaseGeometry

from eeslam.errors import EeslamInputError
from eeslam.world.fields import (
    as_float,
    as_floats,
    as_points,
    as_pose,
    require_key,
    require_mapping,
)
from eeslam.world.raster import faces
from eeslam.world.vector import VectorPlan

#: Folder of the built-in plans.
PLAN_DIR = Path(__file__).resolve().parent / "plans"
#: Circles are polygons with this many vertices (the faces a lidar sees are its edges).
CIRCLE_VERTICES = 48


def builtin_plan_path(name: str) -> Path:
    """Path of the built-in plan ``name`` (``"env1"``, ``"env2"``, ``"env3"``)."""
    path = PLAN_DIR / f"{name}.json"
    if not path.is_file():
        known = sorted(p.stem for p in PLAN_DIR.glob("*.json"))
        raise EeslamInputError(path, "plan", f"no built-in plan {name!r}; known: {known}")
    return path


def _list(doc: Any, key: str, path: Path) -> list[Any]:
    value = doc.get(key, [])
    if not isinstance(value, list):
        raise EeslamInputError(path, key, "expected a list")
    return value


def _obstacles(doc: Any, path: Path, inner_t: float) -> list[BaseGeometry]:
    out: list[BaseGeometry] = []
    for i, line in enumerate(_list(doc, "walls", path)):
        pts = as_points(line, path, f"walls[{i}]", min_count=2)
        geom = shapely.LineString(pts).buffer(0.5 * inner_t, cap_style="flat", join_style="mitre")
        if geom.is_empty:
            raise EeslamInputError(path, f"walls[{i}]", "wall has zero length")
        out.append(geom)
    for i, box in enumerate(_list(doc, "boxes", path)):
        box = require_mapping(box, path, f"boxes[{i}]")
        cx, cy = as_floats(require_key(box, "center_m", path, f"boxes[{i}]."), path,
                           f"boxes[{i}].center_m", 2)
        sx, sy = as_floats(require_key(box, "size_m", path, f"boxes[{i}]."), path,
                           f"boxes[{i}].size_m", 2)
        if sx <= 0 or sy <= 0:
            raise EeslamInputError(path, f"boxes[{i}].size_m", "sizes must be > 0")
        yaw = as_float(box.get("yaw_rad", 0.0), path, f"boxes[{i}].yaw_rad")
        rect = shapely.box(cx - sx / 2, cy - sy / 2, cx + sx / 2, cy + sy / 2)
        out.append(affinity.rotate(rect, yaw, origin=(cx, cy), use_radians=True))
    for i, circ in enumerate(_list(doc, "circles", path)):
        circ = require_mapping(circ, path, f"circles[{i}]")
        cx, cy = as_floats(require_key(circ, "center_m", path, f"circles[{i}]."), path,
                           f"circles[{i}].center_m", 2)
        r = as_float(require_key(circ, "radius_m", path, f"circles[{i}]."), path,
                     f"circles[{i}].radius_m", positive=True)
        out.append(shapely.Point(cx, cy).buffer(r, quad_segs=CIRCLE_VERTICES // 4))
    return out


def read_plan(path: str | Path) -> VectorPlan:
    """Read one plan JSON file (format in the module docstring) into a :class:`VectorPlan`."""
    path = Path(path)
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError, RecursionError) as exc:
        raise EeslamInputError(path, "file", f"cannot read plan JSON: {exc}") from None
    return plan_from_doc(doc, path)


def plan_from_doc(doc: Any, path: Path | str) -> VectorPlan:
    """A :class:`VectorPlan` from a parsed plan document (format in the module docstring);
    ``path`` is named in errors and recorded as the plan's source."""
    path = Path(path)
    doc = require_mapping(doc, path, "document")
    length = as_float(require_key(doc, "length_m", path), path, "length_m", positive=True)
    width = as_float(require_key(doc, "width_m", path), path, "width_m", positive=True)
    outer_t = as_float(doc.get("outer_wall_thickness_m", 0.15), path, "outer_wall_thickness_m",
                       positive=True)
    inner_t = as_float(doc.get("inner_wall_thickness_m", 0.10), path, "inner_wall_thickness_m",
                       positive=True)
    area = as_float(doc.get("area_m2", length * width), path, "area_m2", positive=True)
    ring = shapely.difference(
        shapely.box(-outer_t, -outer_t, length + outer_t, width + outer_t),
        shapely.box(0.0, 0.0, length, width),
    )
    solid = shapely.union_all([ring, *_obstacles(doc, path, inner_t)])
    start = as_pose(doc["start"], path, "start") if doc.get("start") is not None else None
    name = doc.get("name", path.stem)
    return VectorPlan(
        name=str(name),
        solid=solid,
        segments_m=faces(solid),
        start=start,
        area_m2=area,
        source=str(path),
    )
