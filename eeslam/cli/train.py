"""``eeslam-train``: train an agent (``cfg.agent.trainer``, a dotted path to ``train(cfg)``).

Examples
--------
``eeslam-train agent=ddpg_bee env=env2``
    the paper's agent in Env-2, run folder ``results/train/ddpg_bee/seed=0``; run it again to
    resume after an interruption;
``eeslam-train agent=ddpg_bee env=env2 agent.train.total_env_steps=2000000 \
agent.train.ship_dir=pkg://eeslam/checkpoints/ddpg_bee``
    a run of 2·10⁶ env steps, its outputs copied to the shipped checkpoint folder when it
    finishes (``agent.train.wall_time_s`` adds a time box per call; the run resumes exactly);
``eeslam-train agent=d3qn_dopt agent.train.ship_dir=pkg://eeslam/checkpoints/d3qn_dopt``
    the DDS baseline as shipped (Env-2, 10⁶ env steps).

Both agents run on the one harness (:mod:`eeslam.training`); resuming a folder with other
settings than its ``config.yaml`` (except ``eeslam.training.knobs.RESUMABLE_KEYS``) is refused.

Bad input ends the command with exit code 2 and a one-line message.
"""

from __future__ import annotations

import logging
import sys
from pathlib import Path
from typing import Any

import hydra
from hydra.utils import get_method
from omegaconf import DictConfig

from eeslam.errors import EeslamInputError

log = logging.getLogger("eeslam.cli.train")
CONF_DIR = Path(__file__).resolve().parents[1] / "conf"  # eeslam/conf, inside the package


def run(cfg: DictConfig) -> dict[str, Any]:
    """Dispatch to ``cfg.agent.trainer`` (plain function, callable from tests via ``compose``)."""
    path = cfg.agent.get("trainer")
    if not path:
        raise EeslamInputError(None, "agent.trainer",
                               f"agent {cfg.agent.get('name')} is not trainable")
    try:
        trainer = get_method(str(path))
    except Exception as exc:  # noqa: BLE001 - hydra wraps import errors in several types
        raise EeslamInputError(None, "agent.trainer", f"cannot import {path}: {exc}") from exc
    result = trainer(cfg)
    return dict(result) if isinstance(result, dict) else {"result": result}


def main() -> None:
    """Console entry point of ``eeslam-train``."""
    from eeslam.cli.compose_check import exit_on_compose_error
    from eeslam.run_settings import check_run_settings

    errors: list[str] = []
    started: list[bool] = []
    exit_on_compose_error("eeslam-train", CONF_DIR, "train", check_run_settings)

    @hydra.main(version_base="1.3", config_path=str(CONF_DIR), config_name="train")
    def _hydra_main(cfg: DictConfig) -> dict[str, Any]:
        started.append(True)
        try:
            return run(cfg)
        except EeslamInputError as exc:
            errors.append(str(exc))
            return {}

    try:
        _hydra_main()
    except SystemExit as exc:
        if exc.code not in (0, None) and not started:
            sys.exit(2)
        raise
    except EeslamInputError as exc:
        print(f"eeslam-train: error: {exc}", file=sys.stderr)
        sys.exit(2)
    if errors:
        print(f"eeslam-train: error: {errors[0]}", file=sys.stderr)
        sys.exit(2)


if __name__ == "__main__":
    main()
