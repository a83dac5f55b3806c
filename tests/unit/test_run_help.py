"""``eeslam-run --help`` is fast (no Hydra composition, no torch) and describes every setting."""

from __future__ import annotations

import subprocess
import sys
import time

from eeslam.cli.run_help import help_text, top_level_keys
from eeslam.paths import CONF_DIR


def test_help_names_groups_and_describes_every_top_level_setting() -> None:
    text = help_text(CONF_DIR)
    assert "slam        graph, oracle, rbpf" in text and "agent=sb3 agent.path" in text
    keys = top_level_keys(CONF_DIR / "config.yaml")
    assert {"seed", "max_steps", "video", "results_root"} <= {k for k, _, _ in keys}
    assert all(comment for _, _, comment in keys), [k for k, _, c in keys if not c]


def test_help_exits_0_without_importing_torch() -> None:
    code = ("import sys; sys.argv=['eeslam-run','--help']; from eeslam.cli.run import main; "
            "main(); assert 'torch' not in sys.modules and 'eeslam.runner' not in sys.modules")
    t0 = time.perf_counter()
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert "usage: eeslam-run" in out.stdout
    assert time.perf_counter() - t0 < 20  # ~1 s on an idle core; generous under load
