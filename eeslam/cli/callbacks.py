"""Hydra callbacks of ``eeslam-run -m`` (``conf/config.yaml``, ``hydra.callbacks``).

:class:`ScoreAfterMultirun` makes one plain multirun, on any launcher, a complete experiment:
each job prints one line when it ends (progress across the jobs), and when every job has
returned the scoring stage (:func:`eeslam.report.scoring.score_results`) scores the sweep folder
and the failed runs of this multirun are counted, so that ``eeslam-run -m`` exits non-zero
naming them. Jobs never depend on each other, so their order does not matter.
"""

from __future__ import annotations

import logging
import sys
import time
from pathlib import Path
from typing import Any

from hydra.experimental.callback import Callback
from hydra.types import RunMode
from omegaconf import DictConfig, OmegaConf

from eeslam.cli.processes import exit_when_orphaned
from eeslam.errors import EeslamInputError
from eeslam.recording import FAILED, failure_reason, is_finished
from eeslam.report.scoring import score_results

log = logging.getLogger(__name__)


def failed_since(sweep_dir: Path, t0: float) -> list[str]:
    """``"<run folder>: <reason>"`` for every ``FAILED`` marker written at or after ``t0``."""
    out = []
    for marker in sorted(Path(sweep_dir).rglob(FAILED)):
        try:
            fresh = marker.stat().st_mtime >= t0 - 1.0
        except OSError:
            continue
        if fresh and not is_finished(marker.parent):
            out.append(f"{marker.parent}: {failure_reason(marker.parent)}")
    return out


class ScoreAfterMultirun(Callback):
    """Per-job progress line; score the sweep folder after the multirun; record failures."""

    #: failures of the last multirun in this process (read by ``eeslam-run``'s exit code)
    last_failures: list[str] = []

    def __init__(self, reference_method: str = "MC") -> None:
        self.reference_method = reference_method
        self._t0 = time.time()

    def on_multirun_start(self, config: DictConfig, **kwargs: Any) -> None:
        self._t0 = time.time()
        ScoreAfterMultirun.last_failures = []

    def on_job_start(self, config: DictConfig, **kwargs: Any) -> None:
        exit_when_orphaned()  # a worker whose multirun was killed stops too

    def on_job_end(self, config: DictConfig, job_return: Any, **kwargs: Any) -> None:
        if str(OmegaConf.select(config, "hydra.mode", default="")) != str(RunMode.MULTIRUN):
            return  # a single run reports through its exit code and message
        ret = getattr(job_return, "_return_value", None)
        run = ret.get("run", {}) if isinstance(ret, dict) else {}
        status = run.get("status") or ("skipped" if run.get("skipped") else "done")
        where = f"{config.env.name}/{run.get('method', '?')}/seed={config.seed}"
        print(f"eeslam-run: {where}: {status}", file=sys.stderr, flush=True)

    def on_multirun_end(self, config: DictConfig, **kwargs: Any) -> None:
        sweep_dir = Path(str(config.hydra.sweep.dir))
        ScoreAfterMultirun.last_failures = failed_since(sweep_dir, self._t0)
        if not sweep_dir.is_dir():
            return
        try:
            path = score_results(sweep_dir, self.reference_method)
        except EeslamInputError as exc:
            ScoreAfterMultirun.last_failures.append(f"scoring: {exc}")
            return
        print(f"eeslam-run: scored {sweep_dir} -> {path}", file=sys.stderr, flush=True)
