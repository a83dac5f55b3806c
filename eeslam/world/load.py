"""World loaders: the ``_target_`` functions of ``conf/env/*.yaml``.

* :func:`plan_world` -- a built-in plan (``env1``, ``env2``, ``env3``) or a plan JSON file;
* :func:`file_world` -- any supported file, detected by extension and content: a ROS
  ``map_server`` YAML (+ PGM), a HouseExpo JSON, a TurtleBot3 geometry JSON or a plan JSON;
* :func:`grid_world` -- an in-memory ROS grid.

In imported ROS maps unknown cells (-1) are obstacles for the simulator (the robot must not drive
into space nobody mapped), and so are cells ``>= occupied_min_value`` (default 50, for ``scale``
maps). Their ``area_m2`` (the paper's cost) is the free area reachable from the start.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from eeslam.errors import EeslamInputError
from eeslam.types import UNKNOWN, OccupancyGrid, Pose2D
from eeslam.world.base import World
from eeslam.world.fields import PathLike, as_float, as_int, as_pose, check_world_spec
from eeslam.world.houseexpo import houseexpo_plan, is_houseexpo
from eeslam.world.plan import PLAN_DIR, builtin_plan_path, read_plan
from eeslam.world.ros_map import read_ros_map
from eeslam.world.start import check_start, choose_start, reachable_free_area_m2
from eeslam.world.tb3 import is_tb3_geometry, tb3_plan
from eeslam.world.vector import VectorPlan, plan_to_world

StartLike = Sequence[float] | Pose2D | None


def _start(start: StartLike, path: PathLike) -> Pose2D | None:
    return None if start is None else as_pose(start, path, "start")


def _common(clearance: Any, seed: Any, path: PathLike) -> tuple[float, int]:
    c = as_float(clearance, path, "start_clearance_m", lo=0.0)
    s = as_int(seed, path, "seed", lo=0, hi=2**63 - 1)
    return c, s


def plan_world(
    plan: str | Path = "env1",
    resolution_m: float = 0.05,
    margin_m: float = 0.25,
    start: StartLike = None,
    start_clearance_m: float = 0.2,
    seed: int = 0,
) -> World:
    """One of the paper's worlds from its plan (a built-in name or a plan JSON path).

    Parameters
    ----------
    plan
        ``"env1"``, ``"env2"``, ``"env3"`` or a path to a plan JSON (format:
        :mod:`eeslam.world.plan`).
    resolution_m
        Raster cell size (m).
    margin_m
        Free border kept around the outer walls (m).
    start
        ``[x_m, y_m, yaw_rad]`` overriding the plan's start pose.
    start_clearance_m
        Required distance from the start to the nearest obstacle (m).
    seed
        Seeds the start choice when neither the plan nor ``start`` gives one.
    """
    if not isinstance(plan, str | Path):
        raise EeslamInputError(None, "env.plan", f"expected a plan name or path, got {plan!r:.60}")
    path = Path(plan) if str(plan).endswith(".json") else builtin_plan_path(str(plan))
    clearance, seed_int = _common(start_clearance_m, seed, path)
    return plan_to_world(
        read_plan(path), resolution_m, margin_m, _start(start, path), clearance, seed_int, path
    )


def grid_world(
    grid: OccupancyGrid,
    name: str,
    start: StartLike = None,
    start_clearance_m: float = 0.2,
    seed: int = 0,
    occupied_min_value: int = 50,
    path: PathLike = None,
) -> World:
    """A world from a ROS grid: obstacles are unknown cells and cells ``>= occupied_min_value``;
    a grid no run can mean anything in (1 x 1 cells, 1e6 m cells) is refused first."""
    check_world_spec(grid.spec, path)
    clearance, seed_int = _common(start_clearance_m, seed, path)
    data = np.asarray(grid.data)
    occupied = (data == UNKNOWN) | (data >= occupied_min_value) | (data < UNKNOWN)
    pose = _start(start, path)
    if pose is None:
        pose = choose_start(occupied, grid.spec, clearance, np.random.default_rng(seed_int), path)
    check_start(pose, occupied, grid.spec, clearance, path)
    return World(
        name=name,
        spec=grid.spec,
        occupied=np.ascontiguousarray(occupied),
        start=pose,
        area_m2=reachable_free_area_m2(occupied, grid.spec, pose),
        segments_m=None,
        source=str(path) if path is not None else "",
    )


def _json_plan(path: Path) -> VectorPlan:
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError, RecursionError) as exc:
        raise EeslamInputError(path, "file", f"cannot read JSON: {exc}") from None
    if is_tb3_geometry(doc):
        return tb3_plan(doc, path, name=world_name(path))
    if is_houseexpo(doc):
        return houseexpo_plan(doc, path, name=world_name(path))
    if isinstance(doc, dict) and "length_m" in doc:
        return read_plan(path)
    raise EeslamInputError(
        path, "document", "not a HouseExpo plan ('verts'), a TB3 geometry file ('objects') "
        "or an eeslam plan ('length_m')",
    )


def world_name(path: str | Path) -> str:
    """The world name of a file: its stem without ``.geometry`` (``turtlebot3_house``)."""
    name = Path(path).name
    for suffix in (".geometry.json", ".json", ".yaml", ".yml"):
        if name.endswith(suffix):
            return name[: -len(suffix)]
    return Path(path).stem


def file_world(
    path: str,
    resolution_m: float = 0.05,
    margin_m: float = 0.25,
    start: StartLike = None,
    start_clearance_m: float = 0.2,
    seed: int = 0,
    occupied_min_value: int = 50,
) -> World:
    """Load a world from a file, detecting its kind.

    Parameters
    ----------
    path
        A ``map_server`` YAML (``.yaml``/``.yml``; its own resolution is used, ``resolution_m``
        and ``margin_m`` are ignored), or a ``.json`` HouseExpo plan / TB3 geometry / eeslam plan
        (rasterised at ``resolution_m`` with a ``margin_m`` border).
    start
        ``[x_m, y_m, yaw_rad]``; when ``None`` (and the file has none) a start is chosen in the
        largest enclosed free region with clearance ``>= start_clearance_m``, from ``seed``.
    occupied_min_value
        ROS maps only: cells with a value at least this are obstacles.
    """
    if not isinstance(path, str | Path) or not str(path):
        raise EeslamInputError(None, "env.path", "give a map file: env.path=FILE")
    file = Path(path)
    if not file.is_file():
        raise EeslamInputError(file, "env.path", "no such file")
    suffix = file.suffix.lower()
    if suffix in (".yaml", ".yml"):
        grid, _ = read_ros_map(file)
        return grid_world(
            grid, world_name(file), start, start_clearance_m, seed, occupied_min_value, file
        )
    if suffix == ".json":
        clearance, seed_int = _common(start_clearance_m, seed, file)
        plan = _json_plan(file)
        return plan_to_world(
            plan, resolution_m, margin_m, _start(start, file), clearance, seed_int, file
        )
    raise EeslamInputError(
        file, "env.path", "unsupported file type: give a map_server .yaml or a .json plan"
    )


def load_world(source: str | Path, **kwargs: Any) -> World:
    """Convenience: a built-in plan name (``"env1"``) via :func:`plan_world`, else a file via
    :func:`file_world`; ``kwargs`` go to that function."""
    text = str(source)
    if (PLAN_DIR / f"{text}.json").is_file():
        return plan_world(text, **kwargs)
    return file_world(text, **kwargs)
