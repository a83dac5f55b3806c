"""``eeslam-run``: one episode (or a Hydra multirun of them) to run folders.

Examples
--------
``eeslam-run env=env2 agent=frontier slam=rbpf seed=0``
    one run, written to ``results/adhoc/env2/FD/seed=0`` (``hydra.run.dir=DIR`` moves it);
``eeslam-run -m +experiment=paper``
    the paper's protocol as one multirun on any launcher, scored when every job has returned
    (see README, "Sweeps and launchers").

Bad input (a map, a checkpoint, a config value) ends the command with exit code 2 and a
one-line message; so does a config that Hydra cannot compose. In a multirun a failing job
leaves ``FAILED`` in its folder and the others go on; the command then exits 1 naming it.
"""

from __future__ import annotations

import logging
import sys
from pathlib import Path
from typing import Any

import hydra
from hydra.core.hydra_config import HydraConfig
from hydra.errors import HydraException
from hydra.types import RunMode
from omegaconf import DictConfig
from omegaconf.errors import OmegaConfBaseException

from eeslam.cli.processes import exit_on_sigterm, terminate_descendants
from eeslam.errors import EeslamInputError
from eeslam.paths import CONF_DIR as PACKAGE_CONF_DIR

log = logging.getLogger("eeslam.cli.run")
CONF_DIR = PACKAGE_CONF_DIR  # eeslam/conf, inside the package


class _Outcome:
    """What the task function reports back to :func:`main` in a single (non-multirun) run."""

    def __init__(self) -> None:
        self.started = False
        self.error: str | None = None


def _task(cfg: DictConfig, outcome: _Outcome) -> dict[str, Any]:
    from eeslam.recording import RunBusy, is_finished, mark_failed
    from eeslam.runner import run_one

    outcome.started = True
    hc = HydraConfig.get()
    out_dir = Path(hc.runtime.output_dir)
    multirun = hc.mode == RunMode.MULTIRUN
    try:
        return run_one(cfg, out_dir=out_dir, overrides=list(hc.overrides.task))
    except RunBusy as exc:  # another sweep on the same folder runs it: leave it to that one
        if not multirun:  # main() prints the one line
            outcome.error = str(exc)
        else:
            log.warning("%s", exc)
        return {"run": {"status": "busy in another process", "error": str(exc)}}
    except (EeslamInputError, OmegaConfBaseException, HydraException) as exc:
        outcome.error = " ".join(str(exc).split())  # one line
    except Exception as exc:
        if not multirun:
            raise
        outcome.error = " ".join(f"{type(exc).__name__}: {exc}".split())
        log.exception("run failed")
    if multirun:
        # keep the sweep going on every launcher; the folder says why (the exit code too)
        log.error("run failed: %s", outcome.error)
        if not is_finished(out_dir):
            mark_failed(out_dir, outcome.error or "failed")
        return {"run": {"status": "failed", "error": outcome.error}}
    return {}


def main() -> None:
    """Console entry point of ``eeslam-run``."""
    if {"-h", "--help"} & set(sys.argv[1:]):
        from eeslam.cli.run_help import help_text

        sys.stdout.write(help_text(CONF_DIR))
        return
    from eeslam.cli.callbacks import ScoreAfterMultirun  # also registers ${eeslam_variant:}
    from eeslam.cli.compose_check import exit_on_compose_error
    from eeslam.run_settings import check_run_settings

    outcome = _Outcome()

    # the package's conf/ (an absolute path: Hydra resolves a relative one against the
    # module, which fails for console scripts)
    @hydra.main(version_base="1.3", config_path=str(CONF_DIR), config_name="config")
    def _hydra_main(cfg: DictConfig) -> dict[str, Any]:
        return _task(cfg, outcome)

    exit_on_compose_error("eeslam-run", CONF_DIR, "config", check_run_settings)
    multirun = bool({"-m", "--multirun"} & set(sys.argv[1:]))
    if multirun:
        exit_on_sigterm()
    try:
        _hydra_main()
    except (SystemExit, KeyboardInterrupt) as exc:
        if multirun:  # interrupted: the launcher's workers stop too (their runs stay unfinished)
            terminate_descendants()
        if isinstance(exc, SystemExit) and exc.code == 1 and not outcome.started:
            sys.exit(2)  # Hydra has printed its one-line composition error already
        raise
    except EeslamInputError as exc:  # raised outside the task (e.g. by a launcher)
        print(f"eeslam-run: error: {exc}", file=sys.stderr)
        sys.exit(2)
    failures = ScoreAfterMultirun.last_failures
    if failures:
        print(f"eeslam-run: {len(failures)} run(s) failed:", file=sys.stderr)
        for line in failures:
            print(f"  {line}", file=sys.stderr)
        sys.exit(1)
    if outcome.error is not None:
        print(f"eeslam-run: error: {outcome.error}", file=sys.stderr)
        sys.exit(2)


if __name__ == "__main__":
    main()
