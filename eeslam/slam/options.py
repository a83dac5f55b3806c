"""Nested options records: from a nested mapping (a YAML node) to frozen dataclasses and back.

A backend's options are a frozen dataclass whose fields are sections, each itself a frozen
dataclass of plain values (Cartographer's ``Create…Options``). These helpers are shared by
:mod:`eeslam.slam.graph_options` and :mod:`eeslam.slam.rbpf_options`: unknown sections and keys
raise :class:`~eeslam.errors.EeslamInputError` naming the field; values are converted to the
type of the field's default.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import fields
from typing import Any, TypeVar

from eeslam.errors import EeslamInputError

T = TypeVar("T")

#: float options that may be infinite (a time limit that never fires)
INFINITE_OK = frozenset({"after_n_seconds"})


def section_from_mapping(cls: type[T], data: Mapping[str, Any], where: str) -> T:
    """One section record from ``{key: value}``; missing keys take the defaults."""
    names = {f.name: f for f in fields(cls)}  # type: ignore[arg-type]
    kw: dict[str, Any] = {}
    for k, v in data.items():
        if k not in names:
            raise EeslamInputError(None, f"{where}.{k}", f"unknown option (known: {sorted(names)})")
        default = getattr(cls(), k)
        if isinstance(default, tuple):
            v = tuple(float(x) for x in v)
            if len(v) != len(default):
                raise EeslamInputError(None, f"{where}.{k}", f"expected {len(default)} values")
        elif isinstance(default, bool):
            v = bool(v)
        elif isinstance(default, int):
            v = int(v)
        elif isinstance(default, float):
            v = float(v)
            if not math.isfinite(v) and k not in INFINITE_OK:
                raise EeslamInputError(None, f"{where}.{k}", f"must be finite, got {v}")
        kw[k] = v
    return cls(**kw)


def nested_from_mapping(root: type[T], data: Mapping[str, Any] | None, where: str) -> T:
    """Nested mapping (section → key → value) to ``root``; missing keys take the defaults,
    unknown ones raise :class:`EeslamInputError` naming the field."""
    top = {f.name: f for f in fields(root)}  # type: ignore[arg-type]
    kw: dict[str, Any] = {}
    for sec, body in (data or {}).items():
        if sec not in top:
            raise EeslamInputError(None, f"{where}.{sec}",
                                   f"unknown section (known: {sorted(top)})")
        cls = type(getattr(root(), sec))
        if isinstance(body, cls):
            kw[sec] = body
        elif isinstance(body, Mapping):
            kw[sec] = section_from_mapping(cls, body, f"{where}.{sec}")
        else:
            raise EeslamInputError(None, f"{where}.{sec}", "expected a mapping of options")
    return root(**kw)


def nested_to_dict(opts: Any) -> dict[str, dict[str, Any]]:
    """The nested plain-dict form (tuples as lists), as the YAML holds it."""
    out: dict[str, dict[str, Any]] = {}
    for f in fields(opts):
        sec = dataclasses.asdict(getattr(opts, f.name))
        out[f.name] = {k: list(v) if isinstance(v, tuple) else v for k, v in sec.items()}
    return out


def nested_with_overrides(opts: T, dotted: Mapping[str, Any], where: str = "slam") -> T:
    """A copy with ``{"section.key": value}`` overrides applied (validated as the YAML)."""
    nested = nested_to_dict(opts)
    for key, v in dotted.items():
        sec, _, name = key.partition(".")
        if not name:
            raise EeslamInputError(None, key, "expected SECTION.KEY")
        nested.setdefault(sec, {})[name] = v
    return nested_from_mapping(type(opts), nested, where)


def merge_sections(root: type[T], options: T | None, sections: Mapping[str, Any],
                   where: str = "slam") -> T:
    """``options`` (default: ``root()``) with keyword ``sections`` overriding key by key — a
    backend constructor's ``(options=None, **sections)`` convention."""
    if options is None:
        return nested_from_mapping(root, sections, where)
    if not sections:
        return options
    nested = nested_to_dict(options)
    for sec, body in sections.items():
        nested[sec] = {**nested.get(sec, {}), **dict(body)}
    return nested_from_mapping(root, nested, where)
