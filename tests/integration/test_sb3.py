"""SB3 interop: the example trains TD3/SAC/PPO with the map + scan extractor, and the saved
model runs through ``eeslam-run agent=sb3`` into the tables like any other method."""

from __future__ import annotations

import csv
import runpy
import sys
import time
from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir

pytest.importorskip("stable_baselines3")

from eeslam.cli.tables import main as tables_main  # noqa: E402
from eeslam.errors import EeslamInputError  # noqa: E402
from eeslam.report.results import load_results  # noqa: E402
from eeslam.runner import run_one  # noqa: E402
from eeslam.sb3.policy import Sb3Policy, infer_algo  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "train_sb3.py"


def _train(tmp_path: Path, algo: str, steps: int) -> Path:
    out = tmp_path / f"{algo}.zip"
    argv = sys.argv
    sys.argv = [str(EXAMPLE), "--algo", algo, "--steps", str(steps), "--out", str(out)]
    try:
        with pytest.raises(SystemExit) as done:
            runpy.run_path(str(EXAMPLE), run_name="__main__")
    finally:
        sys.argv = argv
    assert done.value.code == 0 and out.is_file()
    return out


def _evaluate_into_tables(tmp_path: Path, model: Path, max_steps: int) -> dict[str, str]:
    """``eeslam-run agent=sb3 agent.path=MODEL`` (and MC, Table 3's reference map) into one
    experiment, then ``eeslam-tables``: Table 3's SB3 row as ``{column: cell}``."""
    for agent in (["agent=sb3", f"agent.path={model}"], ["method=MC"]):
        with initialize_config_dir(config_dir=str(ROOT / "eeslam" / "conf"), version_base="1.3"):
            cfg = compose("config", overrides=[
                *agent, "env=env1", "slam=oracle", f"max_steps={max_steps}",
                f"results_root={tmp_path / 'results'}", "experiment_name=sb3", "progress=false",
                "figure=false"])
        metrics = run_one(cfg)
        assert metrics["run"]["n_steps"] > 0
    assert "SB3" in load_results(tmp_path / "results" / "sb3").methods
    assert tables_main([str(tmp_path / "results" / "sb3"), "--out", str(tmp_path / "t")]) == 0
    with open(tmp_path / "t" / "table3.csv", encoding="utf-8", newline="") as fh:
        rows = [r for r in csv.DictReader(fh) if r["method"] == "SB3"]
    assert len(rows) == 1, rows
    return rows[0]


def test_ppo_example_trains_and_runs_in_the_harness_and_tables(tmp_path: Path) -> None:
    t0 = time.perf_counter()
    model = _train(tmp_path, "ppo", 2048)  # a few thousand steps (4 PPO updates of 512)
    assert time.perf_counter() - t0 < 120
    assert infer_algo(model) == "ppo"
    row = _evaluate_into_tables(tmp_path, model, 40)
    assert row["n_seeds"] == "1" and row["status"] == "1/1 step limit", row
    assert 0.0 < float(row["ssim_mean"]) <= 1.0 and float(row["mse_mean"]) >= 0.0


def test_bad_model_path_is_an_input_error(tmp_path: Path) -> None:
    with pytest.raises(EeslamInputError, match="agent.path"):
        Sb3Policy(str(tmp_path / "missing.zip"))
    (tmp_path / "junk.zip").write_text("no zip", encoding="utf-8")
    with pytest.raises(EeslamInputError, match="not a Stable-Baselines3 model"):
        Sb3Policy(str(tmp_path / "junk.zip"))


@pytest.mark.slow
@pytest.mark.parametrize("algo", ["td3", "sac", "ppo"])
def test_examples_train_longer_and_land_in_the_tables(tmp_path: Path, algo: str) -> None:
    model = _train(tmp_path, algo, 10_000)
    assert infer_algo(model) == algo
    row = _evaluate_into_tables(tmp_path, model, 300)
    assert row["n_seeds"] == "1" and not row["status"].startswith("missing"), row
    assert 0.0 < float(row["ssim_mean"]) <= 1.0
