"""The pipeline's entry points import and answer --help; eeslam-bench reports areas."""

from __future__ import annotations

import pytest

from eeslam import make_tables
from eeslam.cli import bench, check, score


@pytest.mark.parametrize("main", [check.main, bench.main, score.main, make_tables.main])
def test_help_exits_zero(main, capsys) -> None:
    with pytest.raises(SystemExit) as exc:
        main(["--help"])
    assert exc.value.code == 0
    assert "usage:" in capsys.readouterr().out


def test_bench_knows_every_area_and_refuses_unknown(capsys) -> None:
    areas = bench.discover_areas()
    assert areas[:6] == ["sim", "slam", "planning", "metrics", "train", "sweep"]
    assert bench.main(["no_such_area"]) == 2
    assert "unknown area" in capsys.readouterr().err


def test_bench_reports_a_missing_area(monkeypatch: pytest.MonkeyPatch) -> None:
    row = bench.run_area("definitely_not_an_area")
    assert row["status"] == "missing" and "not built yet" in row["error"]


def test_score_missing_folder_exits_2(tmp_path, capsys) -> None:
    assert score.main([str(tmp_path / "nope"), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert "no such folder" in err and "Traceback" not in err


def test_pipeline_stage_reports_a_missing_module(tmp_path) -> None:
    stage = make_tables._python_module_stage("tables", "eeslam.cli.no_such_cli", [], None)
    assert stage.status == "missing" and "does not exist yet" in stage.note
    ok = make_tables._python_module_stage("check", "eeslam.cli.check", ["--help"],
                                          tmp_path / "out.txt")
    assert ok.status == "ok" and "usage:" in (tmp_path / "out.txt").read_text()
