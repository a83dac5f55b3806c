"""Validation of a run's top-level settings where they enter (``conf/config.yaml``).

Each key has one rule: its type (a YAML ``1.5`` is not an integer seed, ``true`` is not a step
count) and its range. :func:`check_run_settings` raises :class:`EeslamInputError` naming the key,
the value and what is allowed, so ``eeslam-run`` exits 2 with one line instead of running
something else than what was asked (``seed=1.5`` as seed 1, ``max_steps=-5`` as a 0-step run
marked done). The groups' values (``slam.*``, ``agent.train.*``, ``env.*``, ...) follow the
same rules, listed in :mod:`eeslam.config_rules`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from eeslam.errors import EeslamInputError


@dataclass(frozen=True)
class Rule:
    """One key: ``kind`` is ``"int"``, ``"float"``, ``"bool"`` or ``"str"``; bounds inclusive
    unless ``open_low`` / ``open_high``; ``nullable`` allows ``null``; a ``"str"`` with
    ``choices`` must be one of them."""

    key: str
    kind: str
    low: float | None = None
    high: float | None = None
    nullable: bool = False
    open_low: bool = False
    open_high: bool = False
    choices: tuple[str, ...] = ()


RULES: tuple[Rule, ...] = (
    Rule("seed", "int", 0, 2**32 - 1),  # numpy's SeedSequence takes any non-negative int
    Rule("max_steps", "int", 1, 10_000_000),
    Rule("map_done_threshold", "float", 0.0, 1.0, nullable=True, open_low=True),
    Rule("torch_threads", "int", 1, 256),
    Rule("progress", "bool"),
    Rule("figure", "bool"),
    Rule("force", "bool"),
    Rule("experiment_name", "str"),
    Rule("video", "bool"),
    Rule("video_every_steps", "int", 1, 1_000_000),
    Rule("video_fps", "float", 0.0, 1000.0, open_low=True),
    Rule("video_format", "str", choices=("mp4", "gif")),
)


def _allowed(rule: Rule) -> str:
    kind = {"int": "an integer", "float": "a number", "bool": "true or false",
            "str": "a name"}[rule.kind]
    if rule.choices:
        kind = "one of " + ", ".join(rule.choices)
    if rule.low is None:
        span = ""
    else:
        lo = "(" if rule.open_low else "["
        hi = ")" if rule.open_high else "]"
        span = f" in {lo}{rule.low:g}, {rule.high:g}{hi}"
    return kind + span + (" or null" if rule.nullable else "")


def _ok_type(rule: Rule, value: Any) -> bool:
    if rule.kind == "bool":
        return isinstance(value, bool)
    if rule.kind == "str":
        if rule.choices:
            return value in rule.choices
        return isinstance(value, str) and value.strip() != "" and "/" not in value
    if isinstance(value, bool):
        return False
    if rule.kind == "int":
        return isinstance(value, int)
    return isinstance(value, int | float) and math.isfinite(float(value))


def check_value(rule: Rule, value: Any, path: str | None = None) -> None:
    """Raise naming ``rule.key`` (in file ``path``, if any) when ``value`` breaks the rule."""
    if value is None and rule.nullable:
        return
    bad = not _ok_type(rule, value)
    if not bad and rule.low is not None and rule.high is not None:
        v = float(value)
        bad = (v < rule.low or v > rule.high or (rule.open_low and v == rule.low)
               or (rule.open_high and v == rule.high))
    if bad:
        raise EeslamInputError(path, rule.key,
                               f"got {value!r:.80}; allowed: {_allowed(rule)}")


def check_run_settings(cfg: Mapping[str, Any]) -> None:
    """Check every top-level run setting present in ``cfg`` (a composed config), then the
    groups' values (:func:`eeslam.config_rules.check_groups`)."""
    for rule in RULES:
        if rule.key in cfg:
            check_value(rule, cfg[rule.key])
    from eeslam.config_rules import check_groups

    check_groups(cfg)
