"""Random indoor floor plans: rooms off a corridor, doors, furniture (``env=generated``).

A plan of ``area_m2`` (20-150 m^2) is laid out in four steps, all drawn from one
``np.random.default_rng(seed)`` so that a seed gives the same plan on every machine:

1. **Outline**: a ``L x W`` rectangle with ``L / W`` uniform in ``[1, aspect_max]`` and
   ``L * W = area_m2`` (both sides snapped to the raster cell).
2. **Corridor**: plans of at least ``corridor_min_area_m2`` get a corridor of width
   ``corridor_width_m`` along the long side, in the middle when both sides can hold rooms of
   ``room_min_side_m``, else along one outer wall.
3. **Rooms**: every region beside the corridor (the whole outline when there is none) is split
   recursively (binary space partition) across its longer side while it is larger than
   ``room_max_area_m2``; each split wall gets one door. A new wall never ends on an existing
   door. Rooms that touch the corridor get a door onto it too, so the rooms form a connected
   graph (a tree through the split doors, plus loops through the corridor).
4. **Furniture**: up to ``max_blocks_per_room`` rectangular blocks per room, each either flush
   with a wall (or a corner) or free-standing, at least ``furniture_gap_m`` from every other
   solid it does not touch and ``door_keepout_m`` from every door, so no block closes a passage.

Doors are ``door_width_m`` wide (clear width between wall ends, always >= 0.7 m). The result is a
plan document in :mod:`eeslam.world.plan`'s format; :func:`generated_world` rasterises it and
checks :func:`eeslam.world.reach.footprint_unreachable` (every free cell reachable by the robot's
footprint, docs/ASSUMPTIONS.md "Generated floor plans"), dropping furniture if it ever failed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace
from typing import Any

import numpy as np

from eeslam.errors import EeslamInputError
from eeslam.world.base import World
from eeslam.world.fields import as_float, as_int
from eeslam.world.plan import plan_from_doc
from eeslam.world.raster import grid_spec_for_bounds, rasterise
from eeslam.world.reach import footprint_unreachable
from eeslam.world.start import clearance_m, draw_start, reachable_region

#: The generator's accepted area range (m^2).
AREA_RANGE_M2 = (20.0, 150.0)
#: Doors are never narrower than this (m), whatever the configuration asks.
MIN_DOOR_M = 0.7


@dataclass(frozen=True)
class LayoutConfig:
    """Knobs of the floor-plan generator (SI units); ``env.layout.<field>=...`` overrides one."""

    aspect_max: float = 1.8              # longest / shortest outer side, drawn in [1, this]
    corridor_min_area_m2: float = 45.0   # plans at least this large get a corridor
    corridor_width_m: tuple[float, float] = (1.2, 1.6)
    room_min_side_m: float = 2.2         # no room side shorter than this
    room_max_area_m2: float = 22.0       # rooms larger than this are split again
    door_width_m: tuple[float, float] = (0.8, 1.0)
    door_end_margin_m: float = 0.25      # door to the end of its wall
    wall_thickness_m: float = 0.1
    max_blocks_per_room: int = 3
    blocks_per_m2: float = 0.12          # Poisson mean of blocks in a room, per m^2
    block_side_m: tuple[float, float] = (0.4, 1.2)
    flush_probability: float = 0.7       # share of blocks placed against a wall
    furniture_gap_m: float = 0.55        # free gap between a block and anything it does not touch
    door_keepout_m: float = 0.7          # no block within this of a door's centre line span
    placement_tries: int = 12            # draws per block before it is skipped


@dataclass(frozen=True)
class Rect:
    """Axis-aligned rectangle ``[x0, x1] x [y0, y1]`` (m), wall centre lines on its edges."""

    x0: float
    y0: float
    x1: float
    y1: float

    @property
    def dx(self) -> float:
        return self.x1 - self.x0

    @property
    def dy(self) -> float:
        return self.y1 - self.y0


@dataclass
class Wall:
    """A straight wall centre line: ``axis`` 0 = horizontal at ``y = at``, 1 = vertical at
    ``x = at``; it spans ``[lo, hi]`` along the other axis; ``doors`` are ``(d0, d1)`` gaps."""

    axis: int
    at: float
    lo: float
    hi: float
    doors: list[tuple[float, float]] = field(default_factory=list)

    def pieces(self) -> list[list[list[float]]]:
        """The wall's solid pieces as centre polylines (doors removed)."""
        cuts = [self.lo]
        for d0, d1 in sorted(self.doors):
            cuts += [d0, d1]
        cuts.append(self.hi)
        out = []
        for a, b in zip(cuts[::2], cuts[1::2], strict=True):
            if b - a > 1e-6:
                ends = [[a, self.at], [b, self.at]] if self.axis == 0 else [[self.at, a],
                                                                            [self.at, b]]
                out.append(ends)
        return out


def _snap(x: float, step: float) -> float:
    return round(x / step) * step


def _add_door(wall: Wall, lo: float, hi: float, cfg: LayoutConfig, rng: np.random.Generator,
              res: float) -> bool:
    """Cut a door into ``wall`` within ``[lo, hi]`` (with end margins); ``False`` if too short."""
    width = max(float(rng.uniform(*cfg.door_width_m)), MIN_DOOR_M)
    a, b = lo + cfg.door_end_margin_m, hi - cfg.door_end_margin_m - width
    if b < a:
        return False
    d0 = _snap(float(rng.uniform(a, b)), res)
    d1 = d0 + math.ceil(width / res - 1e-9) * res
    wall.doors.append((d0, d1))
    return True


def _blocked(walls: list[Wall], axis: int, at: float, ends: tuple[float, float],
             margin: float) -> bool:
    """Would a new wall (``axis``, ``at``) ending on the lines ``ends`` meet a door there?"""
    for w in walls:
        if w.axis == axis or not any(abs(w.at - e) < 1e-6 for e in ends):
            continue
        if w.lo - 1e-6 <= at <= w.hi + 1e-6 and any(
            d0 - margin < at < d1 + margin for d0, d1 in w.doors
        ):
            return True
    return False


def _split(region: Rect, walls: list[Wall], rooms: list[Rect], cfg: LayoutConfig,
           rng: np.random.Generator, res: float) -> None:
    """Binary space partition of ``region`` into rooms, one door per split wall."""
    vertical = region.dx >= region.dy  # split across the longer side
    length = region.dx if vertical else region.dy
    if region.dx * region.dy <= cfg.room_max_area_m2 or length < 2 * cfg.room_min_side_m:
        rooms.append(region)
        return
    lo = (region.x0 if vertical else region.y0) + cfg.room_min_side_m
    hi = (region.x1 if vertical else region.y1) - cfg.room_min_side_m
    ends = (region.y0, region.y1) if vertical else (region.x0, region.x1)
    margin = 0.5 * cfg.wall_thickness_m + 0.05
    for _ in range(8):
        at = _snap(float(rng.uniform(lo, hi)), res)
        if not _blocked(walls, 1 if vertical else 0, at, ends, margin):
            break
    else:
        rooms.append(region)
        return
    wall = Wall(1 if vertical else 0, at, ends[0], ends[1])
    _add_door(wall, ends[0], ends[1], cfg, rng, res)
    walls.append(wall)
    r = region
    if vertical:
        parts = (Rect(r.x0, r.y0, at, r.y1), Rect(at, r.y0, r.x1, r.y1))
    else:
        parts = (Rect(r.x0, r.y0, r.x1, at), Rect(r.x0, at, r.x1, r.y1))
    for part in parts:
        _split(part, walls, rooms, cfg, rng, res)


def _corridor(length: float, width: float, cfg: LayoutConfig, rng: np.random.Generator,
              res: float) -> tuple[Rect | None, list[Rect]]:
    """The corridor (or ``None``) and the regions beside it, in a ``length x width`` outline."""
    whole = Rect(0.0, 0.0, length, width)
    if length * width < cfg.corridor_min_area_m2:
        return None, [whole]
    cw = _snap(float(rng.uniform(*cfg.corridor_width_m)), res)
    side = cfg.room_min_side_m
    if width >= 2 * side + cw:
        # max(): at width == 2 side + cw the difference can round below side
        y0 = _snap(float(rng.uniform(side, max(side, width - side - cw))), res)
    elif width >= side + cw:
        y0 = 0.0 if rng.random() < 0.5 else width - cw
    else:
        return None, [whole]
    y1 = y0 + cw
    regions = [r for r in (Rect(0.0, 0.0, length, y0), Rect(0.0, y1, length, width)) if r.dy > 0]
    return Rect(0.0, y0, length, y1), regions


def _rect_gap(a: Rect, b: Rect) -> float:
    """Euclidean gap between two rectangles (0 when they touch or overlap)."""
    gx = max(b.x0 - a.x1, a.x0 - b.x1, 0.0)
    gy = max(b.y0 - a.y1, a.y0 - b.y1, 0.0)
    return math.hypot(gx, gy)


def _inner(room: Rect, outline: Rect, half_t: float) -> Rect:
    """The free interior of a room: inner walls (centre lines on its edges) are ``2 half_t``
    thick, the outer walls lie outside ``outline``."""
    return Rect(
        room.x0 + (half_t if room.x0 > outline.x0 + 1e-6 else 0.0),
        room.y0 + (half_t if room.y0 > outline.y0 + 1e-6 else 0.0),
        room.x1 - (half_t if room.x1 < outline.x1 - 1e-6 else 0.0),
        room.y1 - (half_t if room.y1 < outline.y1 - 1e-6 else 0.0),
    )


def _block_ok(block: Rect, inner: Rect, placed: list[Rect], doors: list[Rect],
              cfg: LayoutConfig) -> bool:
    """Inside the room's interior, touching a side or ``furniture_gap_m`` from it, apart from
    other blocks and door zones."""
    gaps = (block.x0 - inner.x0, inner.x1 - block.x1, block.y0 - inner.y0, inner.y1 - block.y1)
    if min(gaps) < -1e-9 or any(1e-6 < g < cfg.furniture_gap_m for g in gaps):
        return False
    if any(_rect_gap(block, other) < cfg.furniture_gap_m for other in placed):
        return False
    return all(_rect_gap(block, d) >= cfg.door_keepout_m for d in doors)


def _draw_block(inner: Rect, cfg: LayoutConfig, rng: np.random.Generator, res: float) -> Rect:
    sx, sy = (_snap(float(rng.uniform(*cfg.block_side_m)), res) for _ in range(2))
    x0 = _snap(float(rng.uniform(inner.x0, inner.x1 - sx)), res)
    y0 = _snap(float(rng.uniform(inner.y0, inner.y1 - sy)), res)
    if rng.random() < cfg.flush_probability:
        side = int(rng.integers(4))
        if side == 0:
            x0 = inner.x0
        elif side == 1:
            x0 = inner.x1 - sx
        elif side == 2:
            y0 = inner.y0
        else:
            y0 = inner.y1 - sy
    return Rect(x0, y0, x0 + sx, y0 + sy)


def _furnish(rooms: list[Rect], outline: Rect, walls: list[Wall], cfg: LayoutConfig,
             rng: np.random.Generator, res: float) -> list[Rect]:
    doors = [
        Rect(d0, w.at, d1, w.at) if w.axis == 0 else Rect(w.at, d0, w.at, d1)
        for w in walls
        for d0, d1 in w.doors
    ]
    blocks: list[Rect] = []
    for room in rooms:
        inner = _inner(room, outline, 0.5 * cfg.wall_thickness_m)
        n = min(int(rng.poisson(cfg.blocks_per_m2 * room.dx * room.dy)), cfg.max_blocks_per_room)
        for _ in range(n):
            for _ in range(cfg.placement_tries):
                block = _draw_block(inner, cfg, rng, res)
                if _block_ok(block, inner, blocks, doors, cfg):
                    blocks.append(block)
                    break
    return blocks


def layout_doc(area_m2: float, seed: int, cfg: LayoutConfig | None = None,
               resolution_m: float = 0.05, with_furniture: bool = True) -> dict[str, Any]:
    """A random floor plan of about ``area_m2`` as a plan document (:mod:`eeslam.world.plan`).

    Pure: the same ``(area_m2, seed, cfg, resolution_m)`` always gives the same document.
    """
    cfg = cfg or LayoutConfig()
    rng = np.random.default_rng(seed)
    res = resolution_m
    aspect = float(rng.uniform(1.0, cfg.aspect_max))
    length = _snap(math.sqrt(area_m2 * aspect), res)
    width = _snap(area_m2 / length, res)
    corridor, regions = _corridor(length, width, cfg, rng, res)
    sides = [] if corridor is None else [
        Wall(0, y, 0.0, length) for y in (corridor.y0, corridor.y1) if 0 < y < width
    ]
    walls: list[Wall] = list(sides)
    rooms: list[Rect] = []
    for region in regions:
        _split(region, walls, rooms, cfg, rng, res)
    for room in rooms:
        for wall in sides:
            if min(abs(wall.at - room.y0), abs(wall.at - room.y1)) < 1e-6:
                _add_door(wall, room.x0, room.x1, cfg, rng, res)
    outline = Rect(0.0, 0.0, length, width)
    blocks = _furnish(rooms, outline, walls, cfg, rng, res) if with_furniture else []
    n_rooms = len(rooms) + (corridor is not None)
    return {
        "name": f"gen_a{area_m2:g}_s{seed}",
        "description": f"generated: {n_rooms} spaces, {len(blocks)} blocks, seed {seed}",
        "length_m": length,
        "width_m": width,
        "area_m2": round(length * width, 6),
        "outer_wall_thickness_m": 0.15,
        "inner_wall_thickness_m": cfg.wall_thickness_m,
        "walls": [piece for w in walls for piece in w.pieces()],
        "boxes": [
            {"center_m": [(b.x0 + b.x1) / 2, (b.y0 + b.y1) / 2], "size_m": [b.dx, b.dy]}
            for b in blocks
        ],
        "circles": [],
        "start": None,
    }


def layout_config(layout: Any) -> LayoutConfig:
    """:class:`LayoutConfig` with the fields of the mapping ``layout`` overridden."""
    where = "env.layout"
    if layout is None:
        return LayoutConfig()
    try:
        items = dict(layout)
    except (TypeError, ValueError):
        raise EeslamInputError(None, where, "expected a mapping") from None
    known = {f.name: f for f in fields(LayoutConfig)}
    values: dict[str, Any] = {}
    for key, value in items.items():
        if key not in known:
            raise EeslamInputError(None, f"{where}.{key}", f"unknown key; known: {sorted(known)}")
        default = getattr(LayoutConfig(), key)
        if isinstance(default, tuple):
            pair = tuple(as_float(v, None, f"{where}.{key}", positive=True) for v in value)
            if len(pair) != 2 or pair[0] > pair[1]:
                raise EeslamInputError(None, f"{where}.{key}", "expected [low, high]")
            values[key] = pair
        elif isinstance(default, int):
            values[key] = as_int(value, None, f"{where}.{key}", lo=0, hi=1000)
        else:
            values[key] = as_float(value, None, f"{where}.{key}", lo=0.0)
    return replace(LayoutConfig(), **values)


def generated_world(
    area_m2: float = 60.0,
    seed: int = 0,
    resolution_m: float = 0.05,
    margin_m: float = 0.25,
    start_clearance_m: float = 0.2,
    robot_radius_m: float = 0.105,
    layout: Any = None,
) -> World:
    """A generated floor plan as a :class:`World` (the ``_target_`` of ``conf/env/generated``).

    Parameters
    ----------
    area_m2
        Outline area, in ``[20, 150]`` m^2 (the world's ``area_m2`` is the snapped ``L * W``).
    seed
        Seeds the layout and the start pose (uniform in the free space with clearance
        ``>= start_clearance_m``).
    resolution_m, margin_m
        Raster cell and free border around the outer walls (m).
    robot_radius_m
        Footprint radius for the reachability guarantee.
    layout
        Overrides of :class:`LayoutConfig` fields.
    """
    area = as_float(area_m2, None, "env.area_m2", lo=AREA_RANGE_M2[0], hi=AREA_RANGE_M2[1])
    seed_int = as_int(seed, None, "env.seed", lo=0, hi=2**63 - 1)
    res = as_float(resolution_m, None, "env.resolution_m", positive=True)
    cfg = layout_config(layout)
    for furnished in (True, False):
        doc = layout_doc(area, seed_int, cfg, res, with_furniture=furnished)
        world = _rasterise(doc, res, margin_m, start_clearance_m, robot_radius_m, seed_int)
        if world is not None:
            return world
    raise EeslamInputError(None, "env.layout", f"plan {doc['name']} has unreachable free cells")


def _rasterise(doc: dict[str, Any], res: float, margin_m: float, start_clearance_m: float,
               robot_radius_m: float, seed: int) -> World | None:
    """The plan as a World with a start drawn from ``seed``; ``None`` when the footprint test
    fails. One clearance transform serves both the start choice and the test."""
    where = f"generated:{doc['name']}"
    plan = plan_from_doc(doc, where)
    spec = grid_spec_for_bounds(plan.bounds_m, res, margin_m, where)
    occupied = rasterise(plan.solid, spec)
    clear = clearance_m(occupied, spec)
    rows, cols = np.nonzero(reachable_region(clear >= start_clearance_m))
    if rows.size == 0:
        return None
    start = draw_start(spec, rows, cols, np.random.default_rng(seed))
    if footprint_unreachable(occupied, spec, start, robot_radius_m, clear).any():
        return None
    return World(name=plan.name, spec=spec, occupied=occupied, start=start,
                 area_m2=float(doc["area_m2"]), segments_m=plan.segments_m, source=where)
