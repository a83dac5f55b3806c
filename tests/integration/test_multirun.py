"""One plain Hydra multirun is a whole experiment: run folders named by their settings, resume,
failures named in the exit code on every launcher, scoring after the last job."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from eeslam.recording import is_finished

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
SEARCH = f"hydra.searchpath=[file://{HERE / 'conf'}]"


def _env() -> dict[str, str]:
    return dict(os.environ, PYTHONPATH=os.pathsep.join([str(HERE), os.environ.get(
        "PYTHONPATH", "")]))


def _multirun(root: Path, *args: str, launcher: str = "basic",
              timeout: float = 240) -> subprocess.CompletedProcess:
    cmd = [sys.executable, "-m", "eeslam.cli.run", "-m", SEARCH, "+experiment=tiny",
           f"results_root={root}", f"hydra/launcher={launcher}", *args]
    return subprocess.run(cmd, capture_output=True, text=True, env=_env(), cwd=ROOT,
                          timeout=timeout)


def _finished(root: Path) -> dict[str, Path]:
    return {d.parent.relative_to(root).as_posix(): d.parent
            for d in sorted(root.rglob("DONE"))}


def test_sweep_over_a_key_gives_one_run_per_value_and_rerun_skips_both(tmp_path: Path) -> None:
    proc = _multirun(tmp_path, "agent=circle_fd", "agent.v=0.4,0.6")
    assert proc.returncode == 0, proc.stderr
    runs = _finished(tmp_path)
    assert len(runs) == 2, runs
    variants = {Path(k).parent.name for k in runs}
    assert {v.split(",")[0] for v in variants} == {"agent.v=0.4", "agent.v=0.6"}
    lengths = {json.loads((d / "metrics.json").read_text())["path_length_m"]
               for d in runs.values()}
    assert len(lengths) == 2  # two different results, not one answered twice
    stamps = {k: (d / "DONE").read_text() for k, d in runs.items()}
    again = _multirun(tmp_path, "agent=circle_fd", "agent.v=0.4,0.6")
    assert again.returncode == 0, again.stderr
    assert again.stderr.count(": skipped") == 2
    assert {k: (d / "DONE").read_text() for k, d in _finished(tmp_path).items()} == stamps


@pytest.mark.parametrize("launcher", ["basic", "joblib"])
def test_a_failed_job_is_named_in_the_exit_code_and_the_rest_are_scored(
        tmp_path: Path, launcher: str) -> None:
    proc = _multirun(tmp_path, "agent=circle_fd,broken,circle_mc", launcher=launcher)
    assert proc.returncode == 1, proc.stderr
    assert "1 run(s) failed" in proc.stderr and "actor.weight" in proc.stderr
    assert "Traceback" not in proc.stderr
    failed = list((tmp_path / "tiny" / "tiny" / "DDS").rglob("FAILED"))
    assert len(failed) == 1 and "actor.weight" in failed[0].read_text()
    assert len(failed[0].read_text().strip().splitlines()) == 1
    scores = json.loads((tmp_path / "tiny" / "scores.json").read_text())
    fd = next(v for k, v in scores["mc"].items() if "/FD/" in k)
    assert "/MC/" in fd["reference_run"] and fd["scores"]["mse_unit"] > 0.0


def test_an_unfinished_run_is_redone_and_a_finished_one_kept(tmp_path: Path) -> None:
    assert _multirun(tmp_path, "agent=circle_mc,circle_fd").returncode == 0
    runs = _finished(tmp_path)
    fd = next(d for k, d in runs.items() if "/FD/" in k)
    mc = next(d for k, d in runs.items() if "/MC/" in k)
    (fd / "DONE").unlink()  # as if the sweep had been killed while FD was running
    (fd / "metrics.json").write_text("half-written")
    done_mc = (mc / "DONE").read_text()
    again = _multirun(tmp_path, "agent=circle_mc,circle_fd")
    assert again.returncode == 0, again.stderr
    assert is_finished(fd) and json.loads((fd / "metrics.json").read_text())["run"]["method"]
    assert (mc / "DONE").read_text() == done_mc


def test_a_custom_method_lands_in_the_tables(tmp_path: Path) -> None:
    from eeslam.report.make import make_tables

    assert _multirun(tmp_path, "agent=circle_mc,circle_fd,circle_mine").returncode == 0
    make_tables(tmp_path / "tiny", tmp_path / "out")
    t3 = (tmp_path / "out" / "table3.md").read_text()
    t4 = (tmp_path / "out" / "table4.csv").read_text()
    assert "| tiny | Mine |" in t3 and "| tiny | FD |" in t3 and "| tiny | MC |" in t3
    assert "tiny,Mine,1,ok" in t4


@pytest.mark.slow
def test_killed_multirun_resumes(tmp_path: Path) -> None:
    """A real kill (SIGKILL of the whole process group) of a 2-worker joblib multirun."""
    cmd = [sys.executable, "-m", "eeslam.cli.run", "-m", SEARCH, "+experiment=tiny",
           f"results_root={tmp_path}", "hydra/launcher=joblib", "hydra.launcher.n_jobs=2",
           "agent.sleep_s=0.05", "agent=circle_mc,circle_fd,circle_ours"]
    proc = subprocess.Popen(cmd, env=_env(), cwd=ROOT, start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 120
    while not _finished(tmp_path) and time.monotonic() < deadline:
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait(timeout=30)
    first = _finished(tmp_path)
    assert first and len(first) < 3, "the kill came too late to test anything"
    stamps = {k: (d / "DONE").read_text() for k, d in first.items()}
    again = subprocess.run(cmd, env=_env(), cwd=ROOT, capture_output=True, text=True,
                           timeout=300)
    assert again.returncode == 0, again.stderr
    assert len(_finished(tmp_path)) == 3
    assert all((first[k] / "DONE").read_text() == v for k, v in stamps.items())
