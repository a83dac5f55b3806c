"""eeslam-check: the CI gate names every violated bound (a planted regression fails it)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml
from fake_runs import write_run, write_scores

from eeslam.cli import check

THRESHOLDS = {
    "experiments": {
        "ci": {
            "*": {"*": {"collided": {"max": 0}}},
            "env1": {
                "MC": {"completeness": {"min": 0.9}, "ssim": {"min": 0.99}},
                "FD": {"completeness": {"min": 0.9}, "ssim": {"min": 0.5},
                       "cost_j_per_m2.printed": {"max": 30.0}},
            },
        }
    }
}


def _run(root: Path, env: str, method: str, seed: int = 0, done: bool = True,
         ssim: float | None = 0.8, experiment: str = "ci", **metrics) -> None:
    body = {"path_length_m": 1.0, "time_s": 2.0, "completeness": 0.97, "collided": False,
            "cost_j_per_m2": {"printed": 12.0}}
    body.update(metrics)
    d = write_run(root, env, method, seed, body, done=done, experiment=experiment)
    scores = json.loads((root / "scores.json").read_text()) if (root / "scores.json").is_file() \
        else {}
    wanted = {k: {"mse": v["scores"]["mse_unit"], "psnr_db": v["scores"]["psnr_db_unit"],
                  "ssim": v["scores"]["ssim_unit"]} for k, v in scores.get("mc", {}).items()}
    if done and ssim is not None:
        wanted[d.relative_to(root).as_posix()] = {"mse": 0.1, "psnr_db": 10.0, "ssim": ssim}
    write_scores(root, wanted)


@pytest.fixture()
def thresholds(tmp_path: Path) -> Path:
    p = tmp_path / "thresholds.yaml"
    p.write_text(yaml.safe_dump(THRESHOLDS))
    return p


def _good(root: Path) -> None:
    _run(root, "env1", "MC", ssim=1.0)
    _run(root, "env1", "FD")


def test_all_bounds_hold(tmp_path: Path, thresholds: Path, capsys) -> None:
    _good(tmp_path / "ci")
    assert check.main([str(tmp_path / "ci"), "--thresholds", str(thresholds)]) == 0
    assert "all bounds hold (2 run(s)" in capsys.readouterr().out


def test_planted_regression_names_every_violation(tmp_path: Path, thresholds: Path,
                                                  capsys) -> None:
    root = tmp_path / "ci"
    _run(root, "env1", "MC", ssim=1.0)
    _run(root, "env1", "FD", completeness=0.5, collided=True,
         cost_j_per_m2={"printed": 31.5}, ssim=None)
    assert check.main([str(root), "--thresholds", str(thresholds)]) == 1
    out = capsys.readouterr().out
    assert "4 violated bound(s)" in out
    assert "ci/env1/FD/seed=0: completeness = 0.5 violates min 0.9" in out
    assert "ci/env1/FD/seed=0: collided = True violates max 0" in out
    assert "ci/env1/FD/seed=0: cost_j_per_m2.printed = 31.5 violates max 30.0" in out
    assert "ci/env1/FD/seed=0: ssim = None violates min 0.5" in out
    assert "env1/MC" not in out


def test_missing_or_unfinished_run_is_a_violation(tmp_path: Path, thresholds: Path) -> None:
    root = tmp_path / "ci"
    _run(root, "env1", "MC", ssim=1.0)
    _run(root, "env1", "FD", done=False)  # killed before DONE: does not count, and is named
    v = check.check_results(root, check.load_thresholds(thresholds))
    assert [str(x) for x in v] == [
        f"{root}/env1/FD/v0/seed=0: run = unfinished (no DONE) violates finished",
        "ci/env1/FD: finished runs = 0 violates at least 1"]


def test_every_seed_is_checked(tmp_path: Path, thresholds: Path) -> None:
    root = tmp_path / "ci"
    _good(root)
    _run(root, "env1", "MC", seed=1, ssim=1.0)
    _run(root, "env1", "FD", seed=1, completeness=0.2)
    v = check.check_results(root, check.load_thresholds(thresholds))
    assert [x.where for x in v] == ["ci/env1/FD/seed=1"]


@pytest.mark.parametrize("doc,field", [
    ({"experiments": {"ci": {"env1": {"MC": {"ssim": {"least": 1}}}}}}, "ci.env1.MC.ssim"),
    ({"experiments": {"ci": {"env1": {"MC": {"ssim": {"min": "high"}}}}}}, "ssim.min"),
    ({"nothing": 1}, "experiments"),
])
def test_bad_thresholds_exit_2(tmp_path: Path, doc: dict, field: str, capsys) -> None:
    p = tmp_path / "t.yaml"
    p.write_text(yaml.safe_dump(doc))
    _good(tmp_path / "ci")
    assert check.main([str(tmp_path / "ci"), "--thresholds", str(p)]) == 2
    err = capsys.readouterr().err
    assert field in err and err.count("\n") == 1 and "Traceback" not in err


def test_unknown_experiment_and_missing_dir_exit_2(tmp_path: Path, thresholds: Path) -> None:
    _run(tmp_path / "other", "env1", "MC", experiment="other")
    assert check.main([str(tmp_path / "other"), "--thresholds", str(thresholds)]) == 2
    assert check.main([str(tmp_path / "nope"), "--thresholds", str(thresholds)]) == 2


def test_any_experiment_with_bounds_is_checked(tmp_path: Path) -> None:
    p = tmp_path / "t.yaml"
    p.write_text(yaml.safe_dump({"experiments": {"mine": {"*": {"Mine": {
        "completeness": {"min": 0.99}}}}}}))
    _run(tmp_path / "mine", "house", "Mine", experiment="mine")
    v = check.check_results(tmp_path / "mine", check.load_thresholds(p))
    assert [str(x) for x in v] == [
        "mine/house/Mine/seed=0: completeness = 0.97 violates min 0.99"]
    wild = tmp_path / "w.yaml"
    wild.write_text(yaml.safe_dump({"experiments": {"*": {"*": {"*": {
        "completeness": {"min": 0.5}}}}}}))
    assert check.check_results(tmp_path / "mine", check.load_thresholds(wild)) == []


@pytest.mark.parametrize("bound", [".nan", ".inf"])
def test_non_finite_bound_is_refused(tmp_path: Path, bound: str, capsys) -> None:
    p = tmp_path / "t.yaml"
    p.write_text(f"experiments:\n  ci:\n    env1:\n      MC:\n        ssim: {{min: {bound}}}\n")
    _good(tmp_path / "ci")
    assert check.main([str(tmp_path / "ci"), "--thresholds", str(p)]) == 2
    assert "not a finite number" in capsys.readouterr().err


def test_infinite_metric_is_refused_naming_the_run(tmp_path: Path, thresholds: Path,
                                                   capsys) -> None:
    root = tmp_path / "ci"
    _good(root)
    mpath = next((root / "env1" / "FD").rglob("metrics.json"))
    mpath.write_text(mpath.read_text().replace('"completeness": 0.97', '"completeness": Infinity'))
    assert check.main([str(root), "--thresholds", str(thresholds)]) == 2
    err = capsys.readouterr().err
    assert str(mpath) in err and "completeness" in err


def test_a_failed_run_fails_the_gate(tmp_path: Path, thresholds: Path) -> None:
    root = tmp_path / "ci"
    _good(root)
    write_run(root, "env1", "DDS", 0, {}, done=False, failed="ValueError: boom")
    v = check.check_results(root, check.load_thresholds(thresholds))
    assert len(v) == 1 and "failed: ValueError: boom" in str(v[0])


def test_repository_thresholds_file_is_valid() -> None:
    doc = check.load_thresholds(check.DEFAULT_THRESHOLDS)
    assert {"ci", "paper"} <= set(doc["experiments"])
    ci = doc["experiments"]["ci"]["env1_v1"]
    assert set(ci) == {"MC", "FD", "DDS", "Ours", "OursGoal"}
