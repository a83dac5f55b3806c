"""Sweep benchmark: 12 short runs through Hydra's joblib launcher at 1 and at 2 workers.

Each configuration is one ``eeslam-run -m`` subprocess (``hydra/launcher=local``, i.e. the joblib
plugin, with ``hydra.launcher.n_jobs`` = 1 or 2) over ``seed=0..11`` of a short run: the MC
route in Env-1 on ground-truth-pose mapping (at most ``max_steps`` steps, no figures), each into
a fresh results folder. The reference is the 1-worker sweep measured in the same call;
``ratio_vs_reference`` is the speed-up ``wall(1) / wall(2)``. The machine's load average before
each sweep is recorded, since other processes on a shared 2-core machine take cores away from
the workers.

Results go to ``results/bench/sweep.json`` (atomically) and are returned.
"""

from __future__ import annotations

import logging
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from eeslam.atomic import atomic_write_json
from eeslam.paths import REPO_ROOT
from eeslam.recording import is_finished

log = logging.getLogger(__name__)

# MC (route planning + 1200 steps) is long enough per run that a worker's start-up (imports,
# numba caches) does not dominate, and deterministic, so both sweeps do the same work.
RUN_OVERRIDES = ("env=env1", "agent=mc", "slam=oracle", "progress=false", "figure=false")


def sweep_command(workers: int, results_root: Path, n_runs: int, max_steps: int) -> list[str]:
    """The ``eeslam-run -m`` command line of one benchmark sweep."""
    return [
        sys.executable, "-m", "eeslam.cli.run", "-m", "hydra/launcher=local",
        f"hydra.launcher.n_jobs={workers}", f"results_root={results_root}",
        f"experiment_name=bench_w{workers}", f"max_steps={max_steps}",
        f"seed=range(0,{n_runs})", *RUN_OVERRIDES,
    ]


def time_sweep(workers: int, results_root: Path, n_runs: int, max_steps: int,
               timeout_s: float) -> dict[str, Any]:
    """Run one sweep; wall time, runs finished and the load average before it."""
    cmd = sweep_command(workers, results_root, n_runs, max_steps)
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    env = dict(os.environ, NUMBA_NUM_THREADS="1", OMP_NUM_THREADS="1", MPLBACKEND="Agg")
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, cwd=REPO_ROOT, env=env, capture_output=True, text=True,
                          timeout=timeout_s)
    wall = time.perf_counter() - t0
    folder = results_root / f"bench_w{workers}" / "env1" / "MC"
    finished = sum(is_finished(d) for d in folder.rglob("seed=*"))
    if proc.returncode != 0:
        log.error("sweep with %d workers failed: %s", workers, proc.stderr[-2000:])
    return {"workers": workers, "wall_s": wall, "runs_finished": finished,
            "returncode": proc.returncode, "load_avg_1min_before": load}


def run(out_dir: str | Path = "results/bench", n_runs: int = 12, max_steps: int = 1500,
        timeout_s: float = 900.0) -> dict[str, Any]:
    """Measure the 1- and 2-worker sweeps, write ``<out_dir>/sweep.json``, return the dict."""
    with tempfile.TemporaryDirectory(prefix="eeslam-bench-sweep-") as tmp:
        root = Path(tmp)
        one = time_sweep(1, root, n_runs, max_steps, timeout_s)
        two = time_sweep(2, root, n_runs, max_steps, timeout_s)
    ok = one["runs_finished"] == n_runs and two["runs_finished"] == n_runs
    speedup = one["wall_s"] / two["wall_s"] if ok and two["wall_s"] > 0 else None
    result: dict[str, Any] = {
        "area": "sweep",
        "what": f"{n_runs} runs (MC, Env-1, oracle mapping, <= {max_steps} steps) through the "
                "Hydra joblib launcher",
        "n_runs": n_runs,
        "cpu_count": os.cpu_count(),
        "one_worker": one,
        "two_workers": two,
        "speedup_2_vs_1": speedup,
        "ratio_vs_reference": speedup,
        "reference": "the same sweep at 1 worker, measured in this call",
        "ok": ok,
        "command": " ".join(sweep_command(2, Path("<tmp>"), n_runs, max_steps)[1:]),
    }
    atomic_write_json(Path(out_dir) / "sweep.json", result)
    return result


if __name__ == "__main__":
    logging.basicConfig(level=logging.INFO)
    print(run())
