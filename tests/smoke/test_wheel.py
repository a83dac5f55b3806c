"""A built (non-editable) wheel carries everything ``eeslam-run`` reads from the package: the
Hydra configs, the shipped checkpoints, the figure style; the configs name the checkpoints as
``pkg://eeslam/...`` package data. Built offline (``--no-build-isolation``, no dependencies)."""

from __future__ import annotations

import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest
import yaml

from eeslam.paths import CHECKPOINTS_DIR, CONF_DIR, PACKAGE_DIR, resolve_path

ROOT = Path(__file__).resolve().parents[2]


def _package_files(folder: Path) -> set[str]:
    """``eeslam/...`` names of the files under ``folder`` (caches left out)."""
    return {"eeslam/" + p.relative_to(PACKAGE_DIR).as_posix() for p in folder.rglob("*")
            if p.is_file() and "__pycache__" not in p.parts}


def test_shipped_checkpoints_are_named_as_package_data() -> None:
    for name in ("ddpg_bee", "d3qn_dopt"):
        node = yaml.safe_load((CONF_DIR / "agent" / f"{name}.yaml").read_text(encoding="utf-8"))
        assert node["checkpoint"] == f"pkg://eeslam/checkpoints/{name}/policy.pt"
        assert resolve_path(node["checkpoint"]) == CHECKPOINTS_DIR / name / "policy.pt"
        assert (CHECKPOINTS_DIR / name / "policy.pt").is_file()


@pytest.mark.slow
def test_wheel_holds_configs_checkpoints_and_style(tmp_path: Path) -> None:
    src = tmp_path / "src"  # a clean copy: a stale build/ in the checkout would hide omissions
    shutil.copytree(ROOT, src, ignore=shutil.ignore_patterns(
        ".git", ".venv", "build", "*.egg-info", "results", "outputs", "multirun", "__pycache__",
        ".*_cache", "paper_tables"))
    proc = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "--no-index",
         "--quiet", "-w", str(tmp_path), str(src)],
        capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-2000:]
    (wheel,) = tmp_path.glob("eeslam-*.whl")
    with zipfile.ZipFile(wheel) as zf:
        names = set(zf.namelist())
        entry_points = next(zf.read(n).decode() for n in names if n.endswith("entry_points.txt"))
    wanted = _package_files(CONF_DIR) | _package_files(CHECKPOINTS_DIR)
    assert {"eeslam/conf/config.yaml", "eeslam/checkpoints/ddpg_bee/policy.pt",
            "eeslam/checkpoints/d3qn_dopt/policy.pt"} <= wanted
    assert not wanted - names, sorted(wanted - names)
    assert "eeslam/report/eeslam.mplstyle" in names
    assert "eeslam-run = eeslam.cli.run:main" in entry_points
    assert not any(n.startswith(("results/", "tests/")) for n in names)
