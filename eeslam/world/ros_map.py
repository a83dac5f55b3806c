"""ROS ``map_server`` maps: a YAML metadata file plus a PGM image.

YAML keys (ROS wiki ``map_server``, Nav2 ``nav2_map_server``): ``image`` (path relative to the
YAML), ``resolution`` (m/cell), ``origin`` ``[x, y, yaw]`` of the lower-left pixel,
``occupied_thresh``, ``free_thresh``, ``negate`` (default 0 here) and ``mode``
(``trinary`` default, ``scale`` or ``raw``). Pixel decoding follows Nav2's ``map_io``:
``shade = p / maxval``, ``occ = shade if negate else 1 - shade``; trinary: ``occ >
occupied_thresh`` -> 100, ``occ < free_thresh`` -> 0, else -1; scale: the same, with the
in-between values ``rint(100 (occ - free) / (occupied - free))``; raw: ``round(255 shade)`` if
in 0..100 else -1. A nonzero origin yaw is refused (our grids are axis-aligned). An absolute
``image`` path that does not exist is looked up next to the YAML (maps copied between machines).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from eeslam.errors import EeslamInputError
from eeslam.geometry import grid_to_ros_image_rows
from eeslam.types import FREE, OCCUPIED, UNKNOWN, GridSpec, OccupancyGrid
from eeslam.world import yaml12
from eeslam.world.fields import as_float, as_floats, as_int, require_key, require_mapping
from eeslam.world.pgm import encode_pgm, read_pgm

MODES = ("trinary", "scale", "raw")


@dataclass(frozen=True)
class MapMeta:
    """The decoded ``map_server`` YAML."""

    image: Path
    resolution_m: float
    origin_x_m: float
    origin_y_m: float
    origin_yaw_rad: float
    negate: bool
    occupied_thresh: float
    free_thresh: float
    mode: str


def load_yaml(path: str | Path) -> Any:
    """Parse a YAML file, turning every failure into an input error on ``file``."""
    path = Path(path)
    try:
        return yaml12.safe_load(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, yaml.YAMLError, ValueError, RecursionError) as exc:
        raise EeslamInputError(path, "file", "cannot read YAML: " + " ".join(str(exc).split())
                               ) from None


def _image_path(value: Any, yaml_path: Path) -> Path:
    if not isinstance(value, str) or not value.strip():
        raise EeslamInputError(yaml_path, "image", f"expected a file name, got {value!r:.60}")
    image = Path(value)
    candidate = image if image.is_absolute() else yaml_path.parent / image
    if image.is_absolute() and not candidate.is_file():
        candidate = yaml_path.parent / image.name
    return candidate


def parse_map_meta(doc: Any, yaml_path: str | Path) -> MapMeta:
    """Validate a parsed ``map_server`` YAML document."""
    path = Path(yaml_path)
    doc = require_mapping(doc, path, "document")
    image = _image_path(require_key(doc, "image", path), path)
    res = as_float(require_key(doc, "resolution", path), path, "resolution", positive=True)
    ox, oy, yaw = as_floats(require_key(doc, "origin", path), path, "origin", 3)
    if abs(yaw) > 1e-9:
        raise EeslamInputError(path, "origin", f"rotated maps (yaw {yaw} rad) are not supported")
    occ = as_float(require_key(doc, "occupied_thresh", path), path, "occupied_thresh", lo=0, hi=1)
    free = as_float(require_key(doc, "free_thresh", path), path, "free_thresh", lo=0, hi=1)
    if free > occ:
        raise EeslamInputError(path, "free_thresh", f"{free} > occupied_thresh {occ}")
    negate = as_int(doc.get("negate", 0), path, "negate", lo=0, hi=1)
    mode = doc.get("mode", "trinary")
    if mode not in MODES:
        raise EeslamInputError(path, "mode", f"expected one of {MODES}, got {mode!r:.60}")
    return MapMeta(image, res, ox, oy, yaw, bool(negate), occ, free, str(mode))


def decode_pixels(image: np.ndarray, maxval: int, meta: MapMeta) -> np.ndarray:
    """ROS values (int8, -1/0..100) of a PGM image (disk order kept)."""
    shade = image.astype(np.float64) / float(maxval)
    if meta.mode == "raw":
        raw = np.round(shade * 255.0)
        return np.where((raw >= 0) & (raw <= 100), raw, UNKNOWN).astype(np.int8)
    occ = shade if meta.negate else 1.0 - shade
    out = np.full(image.shape, UNKNOWN, dtype=np.int8)
    if meta.mode == "scale" and meta.occupied_thresh > meta.free_thresh:
        mid = np.rint((occ - meta.free_thresh) / (meta.occupied_thresh - meta.free_thresh) * 100)
        out = np.clip(mid, 0, 100).astype(np.int8)
    out[occ > meta.occupied_thresh] = OCCUPIED
    out[occ < meta.free_thresh] = FREE
    return out


def read_ros_map(yaml_path: str | Path) -> tuple[OccupancyGrid, MapMeta]:
    """Read a ``map_server`` map.

    Returns
    -------
    grid, meta
        The grid in ROS values, row 0 at the bottom (``origin`` is the lower-left corner of
        cell ``(0, 0)``), and the YAML metadata.
    """
    path = Path(yaml_path)
    meta = parse_map_meta(load_yaml(path), path)
    image, maxval = read_pgm(meta.image)
    values = grid_to_ros_image_rows(decode_pixels(image, maxval, meta))
    height, width = image.shape
    spec = GridSpec(meta.resolution_m, meta.origin_x_m, meta.origin_y_m, nx=width, ny=height)
    return OccupancyGrid(data=np.ascontiguousarray(values), spec=spec), meta


def encode_pixels(data: np.ndarray, mode: str) -> np.ndarray:
    """PGM samples (8-bit) for ROS values, as Nav2's map_saver writes them.

    trinary: 0 -> 254, 100 -> 0, -1 -> 205 (other values refused); raw: value, -1 -> 255.
    """
    if mode == "trinary":
        if not np.isin(data, (UNKNOWN, FREE, OCCUPIED)).all():
            raise ValueError("trinary maps hold only -1/0/100; write with mode='raw'")
        return np.select([data == FREE, data == OCCUPIED], [254, 0], 205).astype(np.uint8)
    if mode == "raw":
        if not (((data >= 0) & (data <= 100)) | (data == UNKNOWN)).all():
            raise ValueError("values must be -1 or 0..100")
        return np.where(data == UNKNOWN, 255, data).astype(np.uint8)
    raise ValueError(f"cannot write mode {mode!r}; use 'trinary' or 'raw'")


def write_ros_map(
    grid: OccupancyGrid,
    yaml_path: str | Path,
    mode: str = "auto",
    binary: bool = True,
) -> Path:
    """Write ``grid`` as ``<stem>.pgm`` + ``yaml_path`` so that :func:`read_ros_map` returns an
    identical grid (values, resolution, origin, shape).

    Parameters
    ----------
    grid
        ROS values, row 0 at the bottom.
    yaml_path
        The YAML to write; the image goes next to it with the same stem.
    mode
        ``"trinary"`` (-1/0/100 only, thresholds 0.65/0.196 as ROS map_saver), ``"raw"`` (any
        -1..100) or ``"auto"`` (trinary when possible, else raw).
    binary
        P5 (True) or P2 (False) image.
    """
    path = Path(yaml_path)
    data = np.asarray(grid.data)
    if mode == "auto":
        mode = "trinary" if np.isin(data, (UNKNOWN, FREE, OCCUPIED)).all() else "raw"
    pixels = encode_pixels(data, mode)
    image_path = path.with_suffix(".pgm")
    image_path.write_bytes(encode_pgm(grid_to_ros_image_rows(pixels), 255, binary))
    spec = grid.spec
    doc = {
        "image": image_path.name,
        "mode": mode,
        "resolution": float(spec.resolution_m),
        "origin": [float(spec.origin_x_m), float(spec.origin_y_m), 0.0],
        "negate": 0,
        "occupied_thresh": 0.65,
        "free_thresh": 0.196,
    }
    path.write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
    return path
