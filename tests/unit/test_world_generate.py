"""The floor-plan generator: determinism, footprint reachability, doors, area, config group."""

from __future__ import annotations

import numpy as np
import pytest
from hydra import compose, initialize_config_dir

from eeslam.errors import EeslamInputError
from eeslam.factory import build_world
from eeslam.paths import REPO_ROOT
from eeslam.types import GridSpec, Pose2D
from eeslam.world.generate import MIN_DOOR_M, generated_world, layout_doc
from eeslam.world.reach import footprint_unreachable
from eeslam.world.start import clearance_m

CASES = [(a, s) for a in (20, 33, 47, 75, 110, 150) for s in range(6)]
ROBOT_RADIUS_M = 0.105


@pytest.mark.parametrize("area,seed", CASES)
def test_every_free_cell_is_reached_by_the_footprint(area: float, seed: int) -> None:
    world = generated_world(area, seed)
    assert not footprint_unreachable(world.occupied, world.spec, world.start, ROBOT_RADIUS_M).any()
    assert clearance_m(world.occupied, world.spec).max() > 0.5
    assert world.area_m2 == pytest.approx(area, rel=0.03)


def test_footprint_test_finds_a_pocket() -> None:
    """A 0.15 m slot off a room is free but no 0.105 m disc enters it: the test must flag it."""
    spec = GridSpec(resolution_m=0.05, origin_x_m=0.0, origin_y_m=0.0, nx=60, ny=40)
    occ = np.ones(spec.shape, dtype=bool)
    occ[5:35, 5:30] = False    # a 1.25 m x 1.5 m room
    occ[18:21, 30:50] = False  # a 0.15 m wide, 1 m long slot
    bad = footprint_unreachable(occ, spec, Pose2D(0.8, 1.0, 0.0), ROBOT_RADIUS_M)
    assert bad[19, 40] and not bad[:, :30].any()


def test_same_seed_same_plan_other_seed_other_plan() -> None:
    a, b = generated_world(80, 7), generated_world(80, 7)
    assert np.array_equal(a.occupied, b.occupied) and a.start == b.start and a.spec == b.spec
    assert layout_doc(80, 7) == layout_doc(80, 7)
    assert layout_doc(80, 8)["walls"] != layout_doc(80, 7)["walls"]


@pytest.mark.parametrize("area,seed", CASES[::3])
def test_doors_are_at_least_0p7_m_and_rooms_exist(area: float, seed: int) -> None:
    doc = layout_doc(area, seed)
    lines: dict[tuple[str, float], list[tuple[float, float]]] = {}
    for (x0, y0), (x1, y1) in doc["walls"]:
        key, span = (("h", y0), (x0, x1)) if y0 == y1 else (("v", x0), (y0, y1))
        lines.setdefault(key, []).append((min(span), max(span)))
    gaps = []
    for spans in lines.values():
        spans.sort()
        gaps += [b[0] - a[1] for a, b in zip(spans, spans[1:], strict=False) if b[0] > a[1]]
    assert all(g >= MIN_DOOR_M - 1e-9 for g in gaps)
    if area >= 45:
        assert len(gaps) >= 2 and doc["boxes"]


def test_bad_area_is_an_input_error_naming_the_field() -> None:
    with pytest.raises(EeslamInputError) as err:
        generated_world(300, 0)
    assert err.value.field == "env.area_m2"
    with pytest.raises(EeslamInputError) as err:
        generated_world(60, 0, layout={"no_such_knob": 1})
    assert "no_such_knob" in err.value.field


def test_config_group_names_each_plan() -> None:
    with initialize_config_dir(config_dir=str(REPO_ROOT / "eeslam" / "conf"), version_base="1.3"):
        cfg = compose(config_name="config", overrides=["env=generated", "env.seed=3",
                                                       "env.area_m2=40"])
    assert cfg.env.name == "gen_a40_s3"
    world = build_world(cfg.env)
    assert world.name == "gen_a40_s3"
    assert np.array_equal(world.occupied, generated_world(40, 3).occupied)


def test_corridor_fits_an_outline_exactly_two_rooms_and_a_corridor_wide() -> None:
    """6.0 m = 2 x 2.2 m rooms + a 1.6 m corridor: 6.0 - 2.2 - 1.6 rounds below 2.2, which
    made ``rng.uniform`` raise (a training run died on such a draw)."""
    import numpy as np

    from eeslam.world.generate import LayoutConfig, _corridor

    corridor, regions = _corridor(10.0, 6.0, LayoutConfig(), np.random.default_rng(3086), 0.05)
    assert corridor is not None and 0.0 <= corridor.y0 < corridor.y1 <= 6.0
    assert all(r.dy > 0 for r in regions)
