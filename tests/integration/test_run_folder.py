"""run_one / eeslam-run write a complete run folder named by its settings; a finished run is
skipped only for the same settings; scoring is a later stage, independent of run order; bad
input -> 2."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir

from eeslam.errors import EeslamInputError
from eeslam.metrics.tum import read_tum
from eeslam.recording import is_finished
from eeslam.report.scoring import score_results
from eeslam.runner import run_dir_of, run_one

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
SEARCH = f"hydra.searchpath=[file://{HERE / 'conf'}]"
RUN_FILES = {"config.yaml", "meta.json", "traj_true.tum", "traj_est.tum", "traj_est_online.tum",
             "steps.csv", "map.pgm", "map.yaml", "world.pgm", "world.yaml", "metrics.json",
             "run.log", "map_trajectory.png", "DONE"}


def _cfg(tmp_path: Path, *overrides: str):
    with initialize_config_dir(config_dir=str(ROOT / "eeslam" / "conf"), version_base="1.3"):
        return compose("config", overrides=[SEARCH, "+experiment=tiny",
                                            f"results_root={tmp_path}", *overrides])


def _env() -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(HERE), env.get("PYTHONPATH", "")])
    return env


def test_run_folder_contents_and_skip(tmp_path: Path) -> None:
    cfg = _cfg(tmp_path, "agent=circle_ours", "figure=true")
    metrics = run_one(cfg)
    run_dir = run_dir_of(cfg)
    assert run_dir.parent.parent == tmp_path / "tiny" / "tiny" / "Ours"
    assert run_dir.parent.name == metrics["run"]["variant_key"] == metrics["run"]["variant"]
    assert RUN_FILES <= {p.name for p in run_dir.iterdir()}
    assert is_finished(run_dir)
    assert metrics["run"]["n_steps"] == 50 and metrics["run"]["termination"] == "route_done"
    assert metrics["phases"]["explore"]["rows"] == 31  # 30 steps + the prepended start pose
    assert metrics["phases"]["exploit"]["rows"] == 20
    assert metrics["path_length_m"] == pytest.approx(50 * 0.6 * 0.22 * 0.2, rel=1e-6)
    assert read_tum(run_dir / "traj_true.tum").shape == (51, 4)
    meta = json.loads((run_dir / "meta.json").read_text())
    assert meta["packages"]["numpy"] != "not installed" and "git_sha" in meta
    assert "agent:" in (run_dir / "config.yaml").read_text()
    assert "mse" not in metrics  # map quality is the scoring stage's, not the run's
    done_before = (run_dir / "DONE").read_text()
    again = run_one(cfg)
    assert again["run"]["skipped"] is True
    assert (run_dir / "DONE").read_text() == done_before
    forced = run_one(cfg, force=True)
    assert forced["run"]["skipped"] is False


def test_other_settings_make_another_run_folder(tmp_path: Path) -> None:
    a, b = _cfg(tmp_path, "agent=circle_fd"), _cfg(tmp_path, "agent=circle_fd", "agent.v=0.5")
    assert run_dir_of(a) != run_dir_of(b)
    assert run_dir_of(a).parent.parent == run_dir_of(b).parent.parent  # same env/method level
    assert run_dir_of(a).name == "seed=0"
    # presentation does not change a run's identity
    assert run_dir_of(_cfg(tmp_path, "agent=circle_fd", "progress=true")) == run_dir_of(a)
    assert run_dir_of(_cfg(tmp_path, "agent=circle_fd", "seed=1")).parent == run_dir_of(a).parent


def test_a_finished_folder_of_other_settings_is_refused(tmp_path: Path) -> None:
    out = tmp_path / "here"
    run_one(_cfg(tmp_path, "agent=circle_fd"), out_dir=out)
    with pytest.raises(EeslamInputError) as exc:
        run_one(_cfg(tmp_path, "agent=circle_fd", "agent.v=0.5", "max_steps=150"), out_dir=out)
    assert "agent.v" in str(exc.value) and "max_steps" in str(exc.value)
    assert is_finished(out)  # nothing was overwritten
    forced = run_one(_cfg(tmp_path, "agent=circle_fd", "agent.v=0.5"), out_dir=out, force=True)
    assert forced["run"]["skipped"] is False


def _scores_after(order: list[str], root: Path) -> dict:
    for agent in order:
        run_one(_cfg(root, f"agent={agent}"))
    doc = json.loads(score_results(root / "tiny").read_text())
    return {ref: {k.split("/")[1]: v["scores"] for k, v in doc[ref].items()}
            for ref in ("mc", "truth")}


def test_scoring_does_not_depend_on_run_order(tmp_path: Path) -> None:
    first = _scores_after(["circle_fd", "circle_mc"], tmp_path / "a")  # FD before its reference
    second = _scores_after(["circle_mc", "circle_fd"], tmp_path / "b")
    assert first == second
    assert first["mc"]["MC"]["mse_unit"] == 0.0 and first["mc"]["MC"]["identical"]
    assert first["mc"]["FD"]["mse_unit"] > 0.0 and 0.0 < first["mc"]["FD"]["ssim_unit"] < 1.0
    assert first["truth"]["FD"]["mse_unit"] > first["truth"]["MC"]["mse_unit"]  # MC saw more


def test_a_failing_run_leaves_one_line_failed(tmp_path: Path) -> None:
    cfg = _cfg(tmp_path, "agent=broken")
    with pytest.raises(EeslamInputError):
        run_one(cfg)
    failed = run_dir_of(cfg) / "FAILED"
    assert len(failed.read_text().strip().splitlines()) == 1 and "actor.weight" in \
        failed.read_text()


def test_bad_input_propagates_from_run_one(tmp_path: Path) -> None:
    cfg = _cfg(tmp_path, "agent=broken")
    with pytest.raises(EeslamInputError, match="actor.weight"):
        run_one(cfg)
    assert not is_finished(run_dir_of(cfg))


@pytest.mark.parametrize("args,needle", [
    (["agent=broken"], "ckpt.pt: actor.weight: shape"),
    (["env=no_such_world"], "no_such_world"),
])
def test_cli_bad_input_exits_2_without_traceback(tmp_path: Path, args: list[str],
                                                 needle: str) -> None:
    cmd = [sys.executable, "-m", "eeslam.cli.run", SEARCH, "+experiment=tiny",
           f"results_root={tmp_path}", *args]
    proc = subprocess.run(cmd, capture_output=True, text=True, env=_env(), timeout=120,
                          cwd=ROOT)
    assert proc.returncode == 2, proc.stderr
    assert needle in proc.stderr
    assert "Traceback" not in proc.stderr


@pytest.mark.slow
def test_cli_writes_hydra_run_dir(tmp_path: Path) -> None:
    out = tmp_path / "anywhere"
    cmd = [sys.executable, "-m", "eeslam.cli.run", SEARCH, "+experiment=tiny",
           "agent=circle_fd", "figure=true", f"hydra.run.dir={out}"]
    proc = subprocess.run(cmd, capture_output=True, text=True, env=_env(), timeout=120,
                          cwd=ROOT)
    assert proc.returncode == 0, proc.stderr
    assert is_finished(out) and (out / "map.pgm").is_file() and (out / "run.log").is_file()
    assert "run tiny/FD/seed=0" in (out / "run.log").read_text()


def test_a_run_held_by_another_process_is_left_alone(tmp_path: Path) -> None:
    import multiprocessing as mp

    from eeslam.recording import RunBusy, run_lock

    cfg = _cfg(tmp_path, "agent=circle_fd")
    run_dir = run_dir_of(cfg)
    ready, release = mp.get_context("fork").Event(), mp.get_context("fork").Event()

    def hold() -> None:
        with run_lock(run_dir):
            ready.set()
            release.wait(30)

    holder = mp.get_context("fork").Process(target=hold)
    holder.start()
    try:
        assert ready.wait(30)
        with pytest.raises(RunBusy, match="another process"):
            run_one(cfg)
        assert not (run_dir / "config.yaml").exists()  # nothing was touched
    finally:
        release.set()
        holder.join(30)
    assert run_one(cfg)["run"]["skipped"] is False  # the lock went with its holder


@pytest.mark.parametrize("content", [b"\xff\xfe not utf-8", b"{broken", b"[1, 2]"])
def test_a_corrupt_metrics_file_in_a_finished_folder_is_run_again(tmp_path: Path,
                                                                  content: bytes) -> None:
    cfg = _cfg(tmp_path, "agent=circle_fd")
    run_one(cfg)
    (run_dir_of(cfg) / "metrics.json").write_bytes(content)
    again = run_one(cfg)
    assert again["run"]["skipped"] is False and is_finished(run_dir_of(cfg))
    assert json.loads((run_dir_of(cfg) / "metrics.json").read_text())["run"]["method"] == "FD"


def test_a_policy_that_drives_with_nan_fails_in_one_line(tmp_path: Path) -> None:
    cfg = _cfg(tmp_path, "agent=nan_driver")
    with pytest.raises(EeslamInputError, match="returned action .*NaN weights"):
        run_one(cfg)
    reason = (run_dir_of(cfg) / "FAILED").read_text()
    assert "NanPolicy returned action" in reason and not is_finished(run_dir_of(cfg))
