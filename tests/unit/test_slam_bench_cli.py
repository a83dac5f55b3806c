"""``eeslam-slam-bench``: a tiny synthetic CARMEN log end to end, and bad input -> exit 2."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from eeslam.cli.slam_bench import main
from eeslam.geometry import se2_between, se2_compose
from eeslam.sim.lidar import build_cast_grid, cast_rays
from eeslam.sim.testing import multi_room_world
from eeslam.slam.synthetic import loop_path, write_carmen_log, write_relations


def _odometry(truth: np.ndarray, yaw_bias_rad: float) -> np.ndarray:
    """Drifting odometry: true increments with a constant yaw bias per step."""
    d = se2_between(truth[:-1], truth[1:])
    d[:, 2] += yaw_bias_rad
    out = [truth[0]]
    for step in d:
        out.append(se2_compose(out[-1], step))
    return np.array(out)


def _write_log(tmp_path: Path, n_scans: int = 40, yaw_bias_rad: float = 0.01
               ) -> tuple[Path, Path]:
    world = multi_room_world(0.05)
    truth = loop_path(0.15, 1.0)[:n_scans]
    odom = _odometry(truth, yaw_bias_rad)
    angles = np.radians(np.arange(180) - 90.0)
    ranges = cast_rays(build_cast_grid(world.occupied, world.spec), truth, angles, 3.5)
    log = write_carmen_log(tmp_path / "sim.log", odom, ranges)
    rel = write_relations(tmp_path / "sim.relations", truth,
                          [(i, i + 15) for i in range(0, n_scans - 15, 3)])
    return log, rel


def test_cli_runs_graph_on_a_carmen_log(tmp_path: Path, capsys: pytest.CaptureFixture[str]
                                        ) -> None:
    log, rel = _write_log(tmp_path)
    rc = main(["--log", str(log), "--relations", str(rel), "--backend", "graph",
               "--reference", str(log), "--margin-m", "5"])  # APE against its own odometry
    assert rc == 0
    out = json.loads(capsys.readouterr().out)
    for k in ("relations_used", "trans_error_mean_m", "trans_error_std_m", "rot_error_mean_deg",
              "rot_error_std_deg", "scans", "wall_s", "log_duration_s", "scans_per_s",
              "ape_rmse_m"):
        assert k in out
    assert out["scans"] == 40 and out["relations_used"] == 9
    rc = main(["--log", str(log), "--relations", str(rel), "--backend", "graph",
               "--margin-m", "5",
               "--param", "real_time_csm.use_online_correlative_scan_matching=false",
               "--param", "refinement.iterations=0",
               "--param", "loop_search.min_score=2.0"])  # odometry only
    odo = json.loads(capsys.readouterr().out)
    assert odo["trans_error_mean_m"] > 0.04
    assert out["trans_error_mean_m"] < 0.5 * odo["trans_error_mean_m"]
    assert out["rot_error_mean_deg"] < 0.5 * odo["rot_error_mean_deg"]
    assert out["log_duration_s"] == pytest.approx(19.5)


@pytest.mark.parametrize("mutate, needle", [
    (lambda s: s.replace("FLASER 180", "FLASER 179", 1), "line 1"),
    (lambda s: s.replace("host", "1.0 host", 1), "line 1"),
])
def test_cli_bad_log_exit_2_without_traceback(tmp_path: Path, capsys, mutate, needle) -> None:
    log, rel = _write_log(tmp_path, 20)
    log.write_text(mutate(log.read_text()))
    rc = main(["--log", str(log), "--relations", str(rel), "--backend", "graph"])
    err = capsys.readouterr().err
    assert rc == 2 and needle in err and str(log) in err and "Traceback" not in err


def test_cli_skip_bad_lines_and_clock_mismatch(tmp_path: Path, capsys) -> None:
    log, rel = _write_log(tmp_path, 20)
    text = log.read_text().splitlines()
    text[3] = text[3].replace("1.", "x.", 1)
    log.write_text("\n".join(text) + "\n")
    rc = main(["--log", str(log), "--relations", str(rel), "--backend", "graph",
               "--skip-bad-lines", "--margin-m", "5"])
    out = json.loads(capsys.readouterr().out)
    assert rc == 0 and out["skipped_lines"] == 1 and out["scans"] == 19
    rc = main(["--log", str(log), "--relations", str(rel), "--backend", "graph",
               "--skip-bad-lines", "--time-offset-s", "1000"])
    err = capsys.readouterr().err
    assert rc == 2 and "clocks differ" in err
    rc = main(["--log", str(tmp_path / "missing.log"), "--relations", str(rel),
               "--backend", "graph"])
    assert rc == 2


def test_cli_every_2nd_scan_tum_map_and_odometry_reference(tmp_path: Path, capsys) -> None:
    from eeslam.metrics.tum import read_tum

    log, rel = _write_log(tmp_path, 40)
    tum, png = tmp_path / "est.tum", tmp_path / "map.png"
    rc = main(["--log", str(log), "--relations", str(rel), "--backend", "graph",
               "--reference", str(log), "--margin-m", "5", "--every", "2",
               "--save-trajectory", str(tum), "--save-map", str(png)])
    out = json.loads(capsys.readouterr().out)
    assert rc == 0 and out["scans"] == 20 and out["every"] == 2
    assert out["cpu_s"] > 0 and out["scans_per_cpu_s"] > 0
    # no relation pairs two kept scans; raw odometry on the same scans is reported beside the
    # estimate (here the reference is the log's own odometry, so its APE is 0)
    assert out["relations_used"] == 0 and out["trans_error_mean_m"] is None
    assert out["odometry_ape_rmse_m"] < 1e-9 < out["ape_rmse_m"]
    traj = read_tum(tum)  # TUM as evo reads it: t x y z qx qy qz qw
    assert traj.shape == (20, 4)
    assert np.allclose(traj[:, 0], 100.0 + np.arange(0, 40, 2) * 0.5)
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    rc = main(["--log", str(log), "--relations", str(rel), "--backend", "graph",
               "--param", "loop_search.min_scroe=0.5"])
    err = capsys.readouterr().err
    assert rc == 2 and "loop_search.min_scroe" in err
    rc = main(["--log", str(log), "--relations", str(rel), "--backend", "graph",
               "--every", "0"])
    assert rc == 2 and "--every" in capsys.readouterr().err


def test_cli_progress_bar_and_tum_reference(tmp_path: Path, capsys) -> None:
    log, rel = _write_log(tmp_path, 40)
    tum = tmp_path / "est.tum"
    rc = main(["--log", str(log), "--relations", str(rel), "--backend", "graph", "--margin-m",
               "5", "--save-trajectory", str(tum), "--progress"])
    captured = capsys.readouterr()
    assert rc == 0 and "40/40" in captured.err and "scan" in captured.err
    # the estimate read back (evo's TUM reader) as the reference: APE of the same run is 0
    rc = main(["--log", str(log), "--relations", str(rel), "--backend", "graph", "--margin-m",
               "5", "--reference", str(tum), "--no-progress"])
    captured = capsys.readouterr()
    assert rc == 0 and captured.err == ""
    assert json.loads(captured.out)["ape_rmse_m"] < 1e-6
    bad = tmp_path / "bad.tum"
    bad.write_text(tum.read_text(encoding="utf-8") + "1.0 2.0 3.0\n", encoding="utf-8")
    rc = main(["--log", str(log), "--relations", str(rel), "--backend", "graph", "--margin-m",
               "5", "--reference", str(bad)])
    err = capsys.readouterr().err
    assert rc == 2 and f"{bad}: line 41: expected 8 numbers, got 3" in err
    assert len(err.strip().splitlines()) == 1
