"""Tables 3–4 and claims.md from a synthetic results folder with several seeds; bad input."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest
from fake_runs import write_run, write_scores
from scipy import stats

from eeslam.cli.tables import main
from eeslam.errors import EeslamInputError
from eeslam.metrics.cost import REPORTED_COST_FORMULAS, cost_j_per_m2
from eeslam.report.make import make_tables
from eeslam.report.published import load_areas, load_table3, load_table4
from eeslam.report.results import load_results, row_values, validate_metrics
from eeslam.report.stats import bootstrap_ci95, mean_ci95, welch_diff_ci95

AREAS = load_areas()
T3 = {(r.scenario, r.method): r for r in load_table3()}
T4 = {(r.scenario, r.row): r for r in load_table4()}
FOLDER = {"Env-1": "env1", "Env-2": "env2", "Env-3": "env3"}


def _costs(L: float, T: float, m: float, area: float) -> dict:
    return {f: cost_j_per_m2(f, L, T, m, area) for f in REPORTED_COST_FORMULAS}


def _run(env: str, method: str, k: int, rng: np.random.Generator, ssim_shift: float) -> dict:
    """A metrics.json close to the published row (jittered per seed)."""
    area = AREAS[env]
    j = 1.0 + 0.02 * rng.standard_normal()
    row = "Ours/Exploit" if method == "Ours" else method
    p4 = T4[(env, row)]
    L, T = p4.path_length_m.value * j, p4.time_s.value * j
    M = min(1.0, p4.completeness_pct.value / 100.0)
    p3 = T3[(env, method)]
    m = {"path_length_m": L, "time_s": T, "completeness": M, "cost_j_per_m2": _costs(L, T, M, area),
         "scores": {"mse": p3.mse.value * j, "psnr_db": p3.psnr_db.value,
                    "ssim": min(1.0, p3.ssim.value * j
                                + (ssim_shift if method == "Ours" else 0.0))},
         "collided": False, "termination": "map_done"}
    if method == "Ours":
        ex = T4[(env, "Ours/Explor")]
        Le, Te = ex.path_length_m.value * j, ex.time_s.value * j
        Me = ex.completeness_pct.value / 100
        m["phases"] = {
            "explore": {"path_length_m": Le, "time_s": Te, "completeness": Me,
                        "cost_j_per_m2": _costs(Le, Te, Me, area)},
            "exploit": {"path_length_m": L - Le, "time_s": abs(T - Te), "completeness": M,
                        "cost_j_per_m2": _costs(L - Le, abs(T - Te), M, area),
                        "cumulative_path_length_m": L, "cumulative_time_s": T,
                        "cumulative_cost_j_per_m2": _costs(L, T, M, area)},
        }
    return m


def _write_results(root: Path, n_seeds: int = 3, ssim_shift: float = -0.4) -> dict:
    """Finished run folders close to the published rows; Table 3's numbers as scores."""
    rng = np.random.default_rng(7)
    written: dict = {}
    scores: dict = {}
    for env in FOLDER:
        for method in ("MC", "FD", "DDS", "Ours"):
            for k in range(n_seeds):
                m = _run(env, method, k, rng, ssim_shift if env == "Env-3" else 0.0)
                three = m.pop("scores")
                d = write_run(root, FOLDER[env], method, k, m, experiment="paper")
                scores[d.relative_to(root).as_posix()] = three
                written[(env, method, k)] = {**m, **three}
    write_scores(root, scores)
    return written


def _csv(path: Path) -> dict[tuple[str, str], dict[str, str]]:
    with path.open(encoding="utf-8") as fh:
        return {(r["scenario"], r["method"]): r for r in csv.DictReader(fh)}


def test_tables_and_claims_from_synthetic_seeds(tmp_path: Path) -> None:
    written = _write_results(tmp_path / "results")
    paths, not_counted = make_tables(tmp_path / "results", tmp_path / "out")
    assert not_counted == []
    names = sorted(p.name for p in paths)
    assert names == sorted(["claims.md"] + [f"table{t}.{e}" for t in (3, 4)
                                           for e in ("md", "csv", "tex")])
    t3 = _csv(tmp_path / "out" / "table3.csv")
    mse = np.array([written[("Env-1", "FD", k)]["mse"] for k in range(3)])
    row = t3[("Env-1", "FD")]
    assert float(row["mse_mean"]) == pytest.approx(mse.mean())
    half = stats.t.ppf(0.975, 2) * mse.std(ddof=1) / np.sqrt(3)
    assert float(row["mse_ci95"]) == pytest.approx(half)
    assert float(row["mse_published"]) == 0.55
    assert float(row["mse_diff"]) == pytest.approx(mse.mean() - 0.55)
    assert row["n_seeds"] == "3" and row["status"] == "ok"
    t4 = _csv(tmp_path / "out" / "table4.csv")
    assert [k[1] for k in t4 if k[0] == "Env-2"] == ["MC", "FD", "DDS", "Ours Explor",
                                                    "Ours Exploit"]
    ex = t4[("Env-1", "Ours Explor")]
    assert float(ex["path_length_m_published"]) == 24.3
    L = np.mean([written[("Env-1", "Ours", k)]["phases"]["explore"]["path_length_m"]
                 for k in range(3)])
    assert float(ex["path_length_m_mean"]) == pytest.approx(L)
    assert t4[("Env-1", "Ours Exploit")]["cost[printed]_published"] == "-"
    assert float(t4[("Env-3", "MC")]["completeness_pct_mean"]) == pytest.approx(97.9)
    md = (tmp_path / "out" / "table4.md").read_text(encoding="utf-8")
    assert "| Env-1 | Ours Exploit |" in md and "Cost (J/m²) [unhalved]" in md
    assert "\\begin{tabular}" in (tmp_path / "out" / "table3.tex").read_text(encoding="utf-8")
    claims = (tmp_path / "out" / "claims.md").read_text(encoding="utf-8")
    verdict = {ln.split("`")[1]: ln.split("**")[1] for ln in claims.splitlines()
               if ln.startswith("| `")}
    assert verdict["env1_lowest_mse"] == "holds"  # 0.30 vs 0.51 / 0.55, 2 % jitter
    assert verdict["env3_highest_ssim"] == "fails"  # Ours' SSIM moved 0.4 below FD's
    assert verdict["env1_exploit_raises_completeness"] == "holds"
    assert verdict["env1_path_reduction"] == "fails"  # the published numbers do not reduce it
    assert verdict["env3_explore_vs_dds"] == "holds"  # exactly 11.1 pp, as published
    assert verdict["completeness_98_7"] == "holds"
    assert set(verdict.values()) <= {"holds", "fails", "inconclusive"}


def test_one_seed_is_inconclusive(tmp_path: Path) -> None:
    _write_results(tmp_path / "r", n_seeds=1)
    make_tables(tmp_path / "r", tmp_path / "o")
    claims = (tmp_path / "o" / "claims.md").read_text(encoding="utf-8")
    rows = [ln for ln in claims.splitlines() if ln.startswith("| `")]
    assert rows and all("**inconclusive**" in ln for ln in rows)


def test_missing_metrics_is_named_and_allow_missing_marks_it(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    root = tmp_path / "r"
    _write_results(root)
    victim = root / "env2" / "DDS" / "v0" / "seed=1"
    (victim / "metrics.json").unlink()
    with pytest.raises(EeslamInputError) as e:
        load_results(root)
    assert str(victim) in str(e.value)
    assert main([str(root), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert str(victim) in err and "Traceback" not in err
    # the tables are written, and the exit code says a run did not count
    assert main([str(root), "--out", str(tmp_path / "o"), "--allow-missing"]) == 1
    row = _csv(tmp_path / "o" / "table3.csv")[("Env-2", "DDS")]
    assert row["n_seeds"] == "2" and "not counted" in row["status"]
    assert str(victim) in row["status"]


def test_rows_are_what_is_on_disk_failed_runs_are_named(tmp_path: Path) -> None:
    root = tmp_path / "r"
    _write_results(root, n_seeds=2)
    for p in sorted((root / "env3" / "FD").rglob("*"), reverse=True):
        p.unlink() if p.is_file() else p.rmdir()
    write_run(root, "env3", "FD", 0, {}, done=False, failed="RuntimeError: boom",
              experiment="paper")
    make_tables(root, tmp_path / "o")
    row = _csv(tmp_path / "o" / "table4.csv")[("Env-3", "FD")]
    assert row["n_seeds"] == "0" and row["status"].startswith("missing")
    assert "failed: RuntimeError: boom" in row["status"]
    md = (tmp_path / "o" / "table4.md").read_text(encoding="utf-8")
    assert "| Env-3 | FD | missing |" in md


def test_a_custom_method_and_world_get_rows_beside_the_paper_ones(tmp_path: Path) -> None:
    root = tmp_path / "r"
    written = _write_results(root, n_seeds=2)
    base = dict(written[("Env-1", "FD", 0)])
    for k in (0, 1):
        write_run(root, "env1", "Mine", k, {kk: base[kk] for kk in
                                            ("path_length_m", "time_s", "completeness",
                                             "cost_j_per_m2")}, experiment="paper")
        write_run(root, "house", "FD", k, {kk: base[kk] for kk in
                                           ("path_length_m", "time_s", "completeness",
                                            "cost_j_per_m2")}, experiment="paper")
    make_tables(root, tmp_path / "o")
    t4 = _csv(tmp_path / "o" / "table4.csv")
    assert [m for s, m in t4 if s == "Env-1"] == ["MC", "FD", "DDS", "Ours Explor",
                                                  "Ours Exploit", "Mine"]
    assert t4[("Env-1", "Mine")]["path_length_m_published"] == "-"
    assert t4[("house", "FD")]["n_seeds"] == "2"
    assert t4[("house", "FD")]["path_length_m_published"] == "-"
    t3 = _csv(tmp_path / "o" / "table3.csv")
    assert t3[("Env-1", "Mine")]["status"].startswith("missing (2 run(s), none scored")


def test_two_variants_of_a_method_are_two_rows(tmp_path: Path) -> None:
    root = tmp_path / "r"
    m = {"path_length_m": 1.0, "time_s": 2.0, "completeness": 0.9,
         "cost_j_per_m2": {"printed": 1.0}}
    write_run(root, "env1", "FD", 0, m, variant="agent.potential_scale=1,aaaaaaaaaa",
              label="agent.potential_scale=1")
    write_run(root, "env1", "FD", 0, {**m, "path_length_m": 3.0},
              variant="agent.potential_scale=5,bbbbbbbbbb", label="agent.potential_scale=5")
    rs = load_results(root)
    assert len(rs.methods) == 2
    assert rs.methods[0].startswith("FD [agent.potential_scale=1 ")
    assert rs.methods[1].startswith("FD [agent.potential_scale=5 ")
    assert row_values(rs, "Env-1", rs.methods[1], "path_length_m").tolist() == [3.0]


def test_status_names_collisions_and_step_limits(tmp_path: Path) -> None:
    root = tmp_path / "r"
    m = {"path_length_m": 1.0, "time_s": 2.0, "completeness": 0.9,
         "cost_j_per_m2": {"printed": 1.0}}
    write_run(root, "env1", "DDS", 0, {**m, "collided": True, "termination": "collision"})
    write_run(root, "env1", "DDS", 1, {**m, "collided": False, "termination": "step_limit"})
    write_run(root, "env1", "DDS", 2, {**m, "collided": False, "termination": "map_done"})
    make_tables(root, tmp_path / "o")
    row = _csv(tmp_path / "o" / "table4.csv")[("Env-1", "DDS")]
    assert row["status"] == "1/3 collided; 1/3 step limit"


@pytest.mark.parametrize("value", ["Infinity", "NaN", "-Infinity"])
def test_non_finite_metrics_are_rejected_naming_the_run(tmp_path: Path, value: str) -> None:
    root = tmp_path / "r"
    d = write_run(root, "env1", "FD", 0, {"path_length_m": 1.0, "time_s": 2.0,
                                          "completeness": 0.9, "cost_j_per_m2": {"printed": 1.0}})
    text = (d / "metrics.json").read_text().replace('"time_s": 2.0', f'"time_s": {value}')
    (d / "metrics.json").write_text(text)
    with pytest.raises(EeslamInputError) as e:
        load_results(root)
    assert e.value.path == str(d / "metrics.json") and e.value.field == "time_s"


def test_only_finished_runs_count(tmp_path: Path) -> None:
    root = tmp_path / "r"
    m = {"path_length_m": 1.0, "time_s": 2.0, "completeness": 0.9,
         "cost_j_per_m2": {"printed": 1.0}}
    write_run(root, "env1", "FD", 0, m)
    write_run(root, "env1", "FD", 1, {**m, "path_length_m": 9.0}, done=False)
    rs = load_results(root)
    assert row_values(rs, "Env-1", "FD", "path_length_m").tolist() == [1.0]
    assert [why for *_, why in rs.skipped] == ["unfinished (no DONE)"]


@pytest.mark.parametrize("content,field", [
    ("{not json", "line 1"),
    (json.dumps({"path_length_m": 1.0, "time_s": 2.0, "cost_j_per_m2": {}}), "completeness"),
    (json.dumps({"path_length_m": 1.0, "time_s": 2.0, "completeness": 95.0,
                 "cost_j_per_m2": {}}), "completeness"),
    (json.dumps({"path_length_m": "x", "time_s": 2.0, "completeness": 0.9,
                 "cost_j_per_m2": {}}), "path_length_m"),
])
def test_malformed_metrics_names_file_and_field(tmp_path: Path, content: str, field: str) -> None:
    root = tmp_path / "r"
    _write_results(root, n_seeds=2)
    bad = root / "env1" / "MC" / "v0" / "seed=0" / "metrics.json"
    bad.write_text(content, encoding="utf-8")
    with pytest.raises(EeslamInputError) as e:
        load_results(root)
    assert e.value.path == str(bad) and e.value.field == field


def test_ours_needs_phases(tmp_path: Path) -> None:
    with pytest.raises(EeslamInputError) as e:
        validate_metrics(tmp_path / "m.json", {"path_length_m": 1.0, "time_s": 1.0,
                                               "completeness": 0.5, "cost_j_per_m2": {}}, "Ours")
    assert e.value.field == "phases"


def test_results_folder_must_exist(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main([str(tmp_path / "nope")]) == 2
    assert "results folder not found" in capsys.readouterr().err


def test_statistics_by_hand() -> None:
    m, h = mean_ci95([1.0, 2.0, 3.0])
    assert (m, h) == pytest.approx((2.0, stats.t.ppf(0.975, 2) / np.sqrt(3)))
    assert np.isnan(mean_ci95([5.0])[1])
    d, lo, hi = welch_diff_ci95(np.array([3.0, 4.0, 5.0]), np.array([1.0, 2.0, 3.0]))
    assert d == 2.0 and lo < 2.0 < hi
    a = bootstrap_ci95(lambda ms: ms[0] - ms[1], [np.arange(5.0), np.arange(5.0) + 10],
                       np.random.default_rng(0))
    b = bootstrap_ci95(lambda ms: ms[0] - ms[1], [np.arange(5.0), np.arange(5.0) + 10],
                       np.random.default_rng(0))
    assert a == b and a[0] == -10.0 and a[1] < -10.0 < a[2]


def test_compute_run_metrics_output_is_readable_by_the_tables(tmp_path: Path) -> None:
    from eeslam.metrics.run_metrics import compute_run_metrics
    from eeslam.types import FREE, OCCUPIED, GridSpec, OccupancyGrid, Pose2D
    from eeslam.world.base import World

    occ = np.zeros((20, 30), dtype=bool)
    occ[0, :] = occ[-1, :] = occ[:, 0] = occ[:, -1] = True
    world = World("box", GridSpec(0.1, 0, 0, 30, 20), occ, Pose2D(1.0, 1.0, 0.0), 6.0)
    t = np.arange(11) * 0.2
    traj = np.column_stack([t, 1 + 0.1 * np.arange(11), np.ones(11), np.zeros(11)])
    grid = OccupancyGrid(np.where(occ, OCCUPIED, FREE).astype(np.int8), world.spec)
    m = compute_run_metrics(traj, traj, grid, world,
                            phases=["explore"] * 6 + ["exploit"] * 5,
                            completeness_trace=np.linspace(0.5, 1.0, 11))
    write_run(tmp_path / "r", "env1", "Ours", 0, m)
    rs = load_results(tmp_path / "r")
    assert [r.method for r in rs.runs] == ["Ours"]
    np.testing.assert_allclose(row_values(rs, "Env-1", "Ours/Exploit", "path_length_m"), [1.0])
    np.testing.assert_allclose(row_values(rs, "Env-1", "Ours/Explor", "completeness_pct"),
                               [75.0])
    assert row_values(rs, "Env-1", "Ours", "psnr_db").size == 0  # not scored yet


def test_generated_plans_pool_into_one_row_with_an_interval(tmp_path: Path) -> None:
    root = tmp_path / "r"
    lengths = [10.0, 12.0, 14.0, 9.0]
    for i, L in enumerate(lengths):
        write_run(root, f"gen_a30_s{i}", "FD", 0, {"path_length_m": L, "time_s": 2.0 * L,
                                                    "completeness": 0.9,
                                                    "cost_j_per_m2": {"printed": 1.0}})
    write_run(root, "house", "FD", 0, {"path_length_m": 99.0, "time_s": 9.0,
                                       "completeness": 0.9, "cost_j_per_m2": {"printed": 1.0}})
    assert main([str(root), "--out", str(tmp_path / "o"), "--pool", "gen_*=generated"]) == 0
    t4 = _csv(tmp_path / "o" / "table4.csv")
    row = t4[("generated", "FD")]
    assert row["n_seeds"] == "4"
    m, h = mean_ci95(np.array(lengths))
    assert float(row["path_length_m_mean"]) == pytest.approx(m)
    assert float(row["path_length_m_ci95"]) == pytest.approx(h)
    assert t4[("house", "FD")]["n_seeds"] == "1"  # not pooled
    assert main([str(root), "--out", str(tmp_path / "o"), "--pool", "nolabel"]) == 2
