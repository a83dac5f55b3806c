"""The paper's worlds: dimensions, watertight rasters, passable doorways, faces vs raster."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import ndimage

from eeslam.geometry import cell_to_world, world_to_cell
from eeslam.world.coverage import explorable_mask
from eeslam.world.load import plan_world
from eeslam.world.start import clearance_m

EIGHT = ndimage.generate_binary_structure(2, 2)
DIMS = {"env1": (5.5, 4.0), "env2": (10.5, 7.0), "env3": (15.0, 9.0)}


def _component8(free: np.ndarray, row: int, col: int) -> np.ndarray:
    labels, _ = ndimage.label(free, structure=EIGHT)
    return np.asarray(labels == labels[row, col])


def _start_cell(world) -> tuple[int, int]:
    r, c = world_to_cell(world.spec, np.array([world.start.x_m]), np.array([world.start.y_m]))
    return int(r[0]), int(c[0])


@pytest.mark.parametrize("name", ["env1", "env2", "env3"])
def test_dimensions_area_and_start(name: str) -> None:
    world = plan_world(name)
    length, width = DIMS[name]
    assert world.name == name
    assert world.area_m2 == pytest.approx(length * width)
    assert world.spec.resolution_m == 0.05
    # outer walls (0.15 m) + 0.25 m margin on each side
    assert world.spec.width_m == pytest.approx(length + 0.8, abs=0.051)
    assert world.spec.height_m == pytest.approx(width + 0.8, abs=0.051)
    assert world.segments_m is not None and world.segments_m.shape[1] == 4
    seg = world.segments_m
    assert seg[:, [0, 2]].min() == pytest.approx(-0.15) and seg[:, [0, 2]].max() == pytest.approx(
        length + 0.15
    )
    r, c = _start_cell(world)
    assert not world.occupied[r, c]


@pytest.mark.parametrize("name", ["env1", "env2", "env3"])
@pytest.mark.parametrize("res", [0.02, 0.05, 0.07, 0.1, 0.23])
def test_walls_watertight(name: str, res: float) -> None:
    """Free space reachable from the start (8-connected!) stays inside the outer walls."""
    world = plan_world(name, resolution_m=res)
    reach = _component8(~world.occupied, *_start_cell(world))
    x, y = cell_to_world(world.spec, *np.nonzero(reach))
    length, width = DIMS[name]
    assert x.min() > 0.0 and y.min() > 0.0
    assert x.max() < length and y.max() < width
    # free interior area close to the one at 0.05 m (coarse cells widen walls and furniture)
    fine = plan_world(name)
    fine_area = _component8(~fine.occupied, *_start_cell(fine)).sum() * 0.05**2
    assert fine_area == pytest.approx(length * width, rel=0.2)
    assert reach.sum() * res**2 == pytest.approx(fine_area, rel=0.15 if res <= 0.1 else 0.35)


def test_env3_rooms_connected_through_doorways_for_an_inflated_robot() -> None:
    world = plan_world("env3")
    inflated = clearance_m(world.occupied, world.spec) >= 0.105 + 0.15
    labels, _ = ndimage.label(inflated, structure=ndimage.generate_binary_structure(2, 1))
    room_centres = [(2.5, 2.5), (7.5, 3.0), (12.5, 2.5), (4.5, 7.0), (12.0, 8.5), (7.0, 4.5)]
    ids = set()
    for x, y in room_centres:
        r, c = world_to_cell(world.spec, np.array([x]), np.array([y]))
        assert inflated[r[0], c[0]], (x, y)
        ids.add(int(labels[r[0], c[0]]))
    assert len(ids) == 1


def test_env3_rooms_are_separate_without_doorways() -> None:
    """The bottom rooms are walled off from each other: the straight line between their centres
    crosses a wall, i.e. the room structure is real."""
    world = plan_world("env3")
    xs = np.linspace(2.5, 7.5, 200)
    r, c = world_to_cell(world.spec, xs, np.full_like(xs, 2.0))
    assert world.occupied[r, c].any()


@pytest.mark.parametrize("name", ["env1", "env2", "env3"])
def test_faces_and_raster_agree(name: str) -> None:
    world = plan_world(name)
    spec = world.spec
    seg = world.segments_m
    assert seg is not None
    # every face point is within one cell of an occupied cell
    t = np.linspace(0.0, 1.0, 11)
    px = (seg[:, None, 0] * (1 - t) + seg[:, None, 2] * t).ravel()
    py = (seg[:, None, 1] * (1 - t) + seg[:, None, 3] * t).ravel()
    near = ndimage.binary_dilation(world.occupied, structure=EIGHT)
    r, c = world_to_cell(spec, px, py)
    r = np.clip(r, 0, spec.ny - 1)
    c = np.clip(c, 0, spec.nx - 1)
    assert near[r, c].all()
    # the wall faces sit on grid lines at 0.05 m: the raster is exact (inner face x = 0)
    r0, c0 = world_to_cell(spec, np.array([0.025, -0.025]), np.array([1.5, 1.5]))
    assert not world.occupied[r0[0], c0[0]] and world.occupied[r0[1], c0[1]]


def test_explorable_mask_counts_the_interior() -> None:
    world = plan_world("env1")
    mask = explorable_mask(world)
    free = mask & ~world.occupied
    area = free.sum() * world.spec.resolution_m**2
    obstacles = 3 * 4.4 * 0.1  # env1.json (v3): three partitions, 4.4 m inside the outer walls
    assert area == pytest.approx(22.0 - obstacles, abs=0.1)


def test_start_override_and_chosen_start_is_deterministic(tmp_path: Path) -> None:
    world = plan_world("env2", start=[5.0, 5.0, 1.0])
    assert (world.start.x_m, world.start.y_m, world.start.yaw_rad) == (5.0, 5.0, 1.0)
    doc = json.loads((Path(__file__).parents[2] / "eeslam/world/plans/env1.json").read_text())
    doc.pop("start")
    path = tmp_path / "nostart.json"
    path.write_text(json.dumps(doc))
    a = plan_world(str(path), seed=3)
    b = plan_world(str(path), seed=3)
    c = plan_world(str(path), seed=4)
    assert a.start == b.start and a.start != c.start
    assert clearance_m(a.occupied, a.spec)[_start_cell(a)] >= 0.2


def _ring_plan(tmp_path: Path, yaw: float, thickness: float) -> Path:
    """A rotated square room whose walls are thin diagonal boxes."""
    half, boxes = 1.5, []
    for k in range(4):
        a = yaw + k * np.pi / 2
        cx, cy = 2.5 + half * np.cos(a), 2.5 + half * np.sin(a)
        boxes.append({"center_m": [cx, cy], "size_m": [thickness, 2 * half + thickness],
                      "yaw_rad": a})
    doc = {"length_m": 5.0, "width_m": 5.0, "boxes": boxes, "start": [2.5, 2.5, 0.0]}
    path = tmp_path / "ring.json"
    path.write_text(json.dumps(doc))
    return path


@settings(max_examples=25, deadline=None)
@given(
    yaw=st.floats(0.0, np.pi / 2),
    thickness=st.floats(0.005, 0.05),
    res=st.sampled_from([0.05, 0.08, 0.1, 0.13]),
)
def test_thin_diagonal_walls_do_not_leak(yaw: float, thickness: float, res: float) -> None:
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        world = plan_world(str(_ring_plan(Path(tmp), yaw, thickness)), resolution_m=res,
                           start_clearance_m=0.0)
    reach = _component8(~world.occupied, *_start_cell(world))
    x, y = cell_to_world(world.spec, *np.nonzero(reach))
    assert np.hypot(x - 2.5, y - 2.5).max() < 1.5 * np.sqrt(2) + res
