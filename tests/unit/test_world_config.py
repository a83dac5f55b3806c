"""conf/env/*.yaml instantiate Worlds through the factory; the figures are written."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from eeslam.errors import EeslamInputError
from eeslam.factory import build_world
from eeslam.paths import REPO_ROOT, shared_data_path
from eeslam.world.figures import FIGURE_WORLDS, plot_world
from eeslam.world.load import plan_world

CONF = REPO_ROOT / "eeslam" / "conf"
TB3_GEOM = shared_data_path("turtlebot3_worlds", "geometry", "turtlebot3_dqn_stage1.geometry.json")


@pytest.mark.parametrize("name,area", [("env1", 22.0), ("env2", 73.5), ("env3", 135.0)])
def test_env_yaml_builds_the_world(name: str, area: float) -> None:
    cfg = OmegaConf.load(CONF / "env" / f"{name}.yaml")
    assert cfg.name == name
    world = build_world(cfg)
    assert world.name == name and world.area_m2 == area
    cfg.resolution_m = 0.1
    assert build_world(cfg).spec.resolution_m == 0.1


def test_env_map_through_hydra_compose(tmp_path: Path) -> None:
    if not TB3_GEOM.is_file():
        pytest.skip("shared data not available")
    with initialize_config_dir(config_dir=str(CONF / "env"), version_base="1.3"):
        cfg = compose(config_name="map", overrides=[f"path={TB3_GEOM}", "start=[0.5,0.5,0.0]"])
    world = build_world(cfg)
    assert world.name == "turtlebot3_dqn_stage1"
    assert (world.start.x_m, world.start.y_m) == (0.5, 0.5)


def test_env_map_without_path_is_an_input_error() -> None:
    cfg = OmegaConf.load(CONF / "env" / "map.yaml")
    with pytest.raises(Exception) as info:
        build_world(cfg)
    assert "path" in str(info.value)
    cfg.path = "/nonexistent/map.yaml"
    with pytest.raises(EeslamInputError) as err:
        build_world(cfg)
    assert err.value.field == "env.path"


def test_plot_world_writes_a_png(tmp_path: Path) -> None:
    out = plot_world(plan_world("env1", resolution_m=0.1), tmp_path / "w.png", dpi=40)
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_shipped_figures_exist() -> None:
    for name in FIGURE_WORLDS:
        assert (REPO_ROOT / "docs" / "figures" / f"{name}.png").stat().st_size > 5000


@pytest.mark.parametrize("name", ["env1_v1", "env2_v1", "env3_v1", "env1_v2"])
def test_earlier_layouts_stay_loadable_by_name(name: str) -> None:
    """Issue #18 re-laid out Env-1 (twice) and Env-2 (Env-3 kept); the earlier layouts remain
    `env=envK_v1` and `env=env1_v2`."""
    world = build_world(OmegaConf.load(CONF / "env" / f"{name}.yaml"))
    current = build_world(OmegaConf.load(CONF / "env" / f"{name[:4]}.yaml"))
    assert world.name == name and world.area_m2 == current.area_m2 and world.spec == current.spec
    same = np.array_equal(world.occupied, current.occupied)
    assert same == (name == "env3_v1")
