"""Figures from run folders and the REPORT.md page, on a tiny stand-in sweep."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from hydra import compose, initialize_config_dir

from eeslam import figures, make_tables
from eeslam.runner import run_one

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
SEARCH = f"hydra.searchpath=[file://{HERE / 'conf'}]"


@pytest.fixture(scope="module")
def tiny_results(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("res")
    for agent in ("circle_mc", "circle_fd", "circle_ours"):
        with initialize_config_dir(config_dir=str(ROOT / "eeslam" / "conf"), version_base="1.3"):
            cfg = compose("config", overrides=[SEARCH, "+experiment=tiny",
                                               f"results_root={root}", f"agent={agent}"])
        run_one(cfg)
    return root / "tiny"


def test_collect_runs_reads_phases(tiny_results: Path) -> None:
    runs = {r.method: r for r in figures.collect_runs(tiny_results)}
    assert set(runs) == {"MC", "FD", "Ours"}
    ours = runs["Ours"]
    assert ours.traj_true.shape == (51, 4)
    assert ours.phases.count("exploit") == 20 and ours.phases[0] == "explore"


def test_map_image_is_map_server_grey() -> None:
    from eeslam.types import GridSpec, OccupancyGrid

    grid = OccupancyGrid(np.array([[-1, 0, 100]], dtype=np.int8), GridSpec(0.05, 0, 0, 3, 1))
    assert figures.map_image(grid).tolist() == [[205, 254, 0]]


def test_make_figures_and_report(tiny_results: Path, tmp_path: Path) -> None:
    ckpt = tmp_path / "checkpoints"
    (ckpt / "ddpg_bee").mkdir(parents=True)
    (ckpt / "ddpg_bee" / "train_log.csv").write_text("episode,collided\n1,True\n2,False\n")
    out = tmp_path / "paper_tables"
    manifest = figures.make_figures(tiny_results, out, ckpt)
    for name in ("fig8_maps", "fig9_11_trajectories", "evo_trajectories", "fig7_collision_rate",
                 "completeness_vs_time", "completeness_vs_path"):
        assert all(Path(p).is_file() for p in manifest["figures"][name]), name
        assert [Path(p).with_suffix(".pdf") for p in manifest["figures"][name]] == [
            Path(p) for p in manifest["pdf"][name]], name
        assert all(Path(p).read_bytes()[:5] == b"%PDF-" for p in manifest["pdf"][name]), name
    assert "episode_video" in manifest["missing"] and manifest["videos"] == []
    assert "no training log for ['DDS']" in manifest["missing"]["fig7_collision_rate_partial"]
    stages = [make_tables.StageResult("tables", "eeslam-tables ...", "missing", 0.0,
                                      "module eeslam.cli.tables does not exist yet")]
    report = make_tables.write_report(out, tiny_results, stages, "test").read_text()
    assert "| tables | **missing** |" in report
    assert "_table3.md was not written" in report
    assert "![fig8_maps](fig8_maps.png)" in report
    assert "3 run folders" in report and "3 done" in report
    assert json.loads((out / "figures.json").read_text())["figures"]["fig8_maps"]
