"""Issue #20's bad inputs (``hardening_cases.CASES``): each is refused with exit code 2 and one
line naming it, no traceback, nothing planted runs — or, when legitimate, works. The table and
count of docs/HARDENING.md come from the same cases (``python tests/hardening_count.py``)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from hardening_cases import CASES, CODE, Case, try_case

pytest.importorskip("stable_baselines3")


@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_case_is_handled(case: Case, tmp_path: Path) -> None:
    out = try_case(case, tmp_path)
    assert out.handled, f"{case.what}: rc={out.rc}: {out.text}"


def test_every_class_of_the_issue_is_covered() -> None:
    kinds = {c.kind for c in CASES}
    assert {"code execution", "silent acceptance", "traceback", "concurrency",
            "legitimate"} <= kinds
    assert sum(c.kind == CODE for c in CASES) >= 10  # every loader gets a planted file
    assert len({c.id for c in CASES}) == len(CASES)


def test_the_checker_itself_fails_on_a_traceback_and_on_ran_code(tmp_path: Path) -> None:
    def boom(tmp: Path) -> tuple[int, str]:
        raise KeyError("x")

    def ran(tmp: Path) -> tuple[int, str]:
        (tmp / "PWNED").touch()
        return 2, "refused: x"

    assert not try_case(Case("t", CODE, "-", "-", "x", boom), tmp_path).handled
    assert not try_case(Case("r", CODE, "-", "-", "x", ran), tmp_path).handled
    assert not try_case(Case("m", CODE, "-", "-", "x", lambda t: (2, "x\ny")), tmp_path).handled


@pytest.mark.parametrize("args,needle", [
    (["slam=rbpf", "slam.particles.n_particles=0"], "slam.particles.n_particles: got 0"),
    (["-m", "hydra/launcher=joblib", "seed=0,abc"], "seed: got 'abc'"),
    (["env=map", "env.path=MAP"], "dimensions: 1 x 1 cells"),
])
def test_eeslam_run_prints_one_line_and_exits_2(tmp_path: Path, args: list[str],
                                                needle: str) -> None:
    (tmp_path / "one.pgm").write_bytes(b"P5\n1 1\n255\n\xfe")
    (tmp_path / "one.yaml").write_text("image: one.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n"
                                       "occupied_thresh: 0.65\nfree_thresh: 0.196\n")
    args = [a.replace("MAP", str(tmp_path / "one.yaml")) for a in args]
    proc = subprocess.run([sys.executable, "-m", "eeslam.cli.run", *args, "progress=false",
                           f"results_root={tmp_path}"], capture_output=True, text=True,
                          timeout=180)
    err = proc.stderr.strip()
    assert proc.returncode == 2 and needle in err and "\n" not in err, err


def test_eeslam_train_prints_one_line_and_exits_2(tmp_path: Path) -> None:
    proc = subprocess.run([sys.executable, "-m", "eeslam.cli.train",
                           "agent.train.total_env_steps=-1", f"hydra.run.dir={tmp_path}"],
                          capture_output=True, text=True, timeout=180)
    err = proc.stderr.strip()
    assert proc.returncode == 2 and "agent.train.total_env_steps: got -1" in err, err
    assert "\n" not in err and not (tmp_path / "policy.pt").exists()
