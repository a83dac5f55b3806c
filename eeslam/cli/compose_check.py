"""Hydra composition errors as one line, before Hydra starts (``--verbose`` for the full text).

Hydra prints a composition error over several lines (the message, the available options, a hint
about ``HYDRA_FULL_ERROR``). :func:`composition_error` composes the command line's config first —
for a multirun, once per swept value (the other sweeps at their first value), so every group
choice is tried — and returns the error as one line: ``overrides: Could not find 'method/ours'
(available: DDS, FD, MC, Ours, none)``.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any

from hydra import compose, initialize_config_dir
from hydra.core.override_parser.overrides_parser import OverridesParser
from hydra.errors import HydraException
from omegaconf import OmegaConf
from omegaconf.errors import OmegaConfBaseException

from eeslam.errors import EeslamInputError

#: Command-line flags after which Hydra does not compose a job (help, info, shell completion).
NO_JOB_FLAGS = frozenset({"--help", "-h", "--hydra-help", "--info", "-i", "--cfg", "-c",
                          "--shell-completion", "-sc", "--version"})


def one_line(exc: BaseException) -> str:
    """The first line of a Hydra/OmegaConf error, with the available options when it lists
    them."""
    text = str(exc) + ("\n" + str(exc.__cause__) if exc.__cause__ is not None else "")
    lines = [ln.strip() for ln in text.splitlines() if ln.strip()]
    if not lines:
        return type(exc).__name__
    head = lines[0]
    if any(ln.startswith("Available options") for ln in lines):
        start = next(i for i, ln in enumerate(lines) if ln.startswith("Available options"))
        opts = []
        for ln in lines[start + 1:]:
            if ln.startswith(("Config search path", "provider=", "See ", "Set the")):
                break
            opts.append(ln)
        return f"{head} (available: {', '.join(opts)})"
    detail = next((ln for ln in lines[1:] if not ln.startswith(("See ", "Set the", "full_key",
                                                                "object_type", "To append"))),
                  "")
    return f"{head} {detail}".strip()


def _jobs(overrides: Sequence[str]) -> Iterator[list[str]]:
    parsed = OverridesParser.create().parse_overrides(list(overrides))
    fixed = [str(o.input_line) for o in parsed if not o.is_sweep_override()]
    sweeps = [(o.get_key_element(), list(o.sweep_string_iterator())) for o in parsed
              if o.is_sweep_override()]
    firsts = [f"{k}={vals[0]}" for k, vals in sweeps if vals]
    yield [*fixed, *firsts]
    for i, (key, vals) in enumerate(sweeps):
        for v in vals[1:]:
            yield [*fixed, *firsts[:i], f"{key}={v}", *firsts[i + 1:]]


def _with_sweeper_params(config_name: str, overrides: list[str], jobs: list[list[str]]
                         ) -> list[list[str]]:
    """The jobs of the command line plus the values of ``hydra.sweeper.params`` (set by an
    experiment file), which the command line overrides key by key as Hydra's sweeper does."""
    cfg = compose(config_name, overrides=jobs[0], return_hydra_config=True)
    params = OmegaConf.select(cfg, "hydra.sweeper.params", default=None) or {}
    given = {o.split("=", 1)[0].lstrip("+~") for o in overrides if "=" in o}
    extra = [f"{k}={v}" for k, v in params.items() if str(k) not in given]
    return list(_jobs([*overrides, *extra])) if extra else jobs


def composition_error(config_dir: Path, config_name: str, argv: Sequence[str]) -> str | None:
    """The one-line composition error of a command line (``None`` when it composes)."""
    found = first_error(config_dir, config_name, argv)
    return None if found is None else found[1]


def first_error(config_dir: Path, config_name: str, argv: Sequence[str],
                check: Callable[[Any], None] | None = None) -> tuple[str, str] | None:
    """Compose every job of a command line and run ``check`` (a validation raising
    :class:`EeslamInputError`, e.g. :func:`eeslam.run_settings.check_run_settings`) on each.

    Returns ``("overrides", line)`` for a composition error, ``("config", line)`` for a value
    that ``check`` refuses, ``None`` when every job composes and passes.
    """
    if NO_JOB_FLAGS & set(argv):
        return None
    overrides = [a for a in argv if not a.startswith("-")]
    try:
        jobs = list(_jobs(overrides))
    except HydraException as exc:
        return "overrides", one_line(exc)
    try:
        with initialize_config_dir(config_dir=str(config_dir), version_base="1.3",
                                   job_name="check"):
            if {"-m", "--multirun"} & set(argv):  # an experiment's own sweep, too
                jobs = _with_sweeper_params(config_name, overrides, jobs)
            for job in jobs:
                cfg = compose(config_name, overrides=job, return_hydra_config=True)
                if check is not None:
                    job_cfg = OmegaConf.masked_copy(cfg, [str(k) for k in cfg if k != "hydra"])
                    check(job_cfg)
    except EeslamInputError as exc:
        return "config", " ".join(str(exc).split())
    except (HydraException, OmegaConfBaseException, ValueError) as exc:
        return "overrides", one_line(exc)
    return None


def exit_on_compose_error(prog: str, config_dir: Path, config_name: str,
                          check: Callable[[Any], None] | None = None) -> None:
    """The pre-flight of ``eeslam-run`` / ``eeslam-train``: with ``--verbose`` in ``sys.argv``
    drop it (Hydra then prints its own full errors); otherwise compose every job of the command
    line with :func:`first_error` and exit 2 with one line on the first problem."""
    import sys

    args = sys.argv[1:]
    if "--verbose" in args:
        sys.argv.remove("--verbose")
        return
    found = first_error(config_dir, config_name, args, check)
    if found is not None:
        kind, error = found
        hint = " (--verbose for Hydra's full message)" if kind == "overrides" else ""
        print(f"{prog}: error: {kind}: {error}{hint}", file=sys.stderr)
        sys.exit(2)
