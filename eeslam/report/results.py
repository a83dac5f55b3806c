"""Read a results folder as it is on disk: every run folder, any environment, any method.

A run folder is any ``.../seed=<k>/`` below the results folder (the harness writes
``<env>/<method>/<variant>/seed=<k>/``). Only *finished* runs (``metrics.json`` + ``DONE``)
count; a folder with ``FAILED``, or one that never finished, is recorded in
:attr:`ResultsSet.skipped` with its reason so the tables' status column names it. A finished run
whose ``metrics.json`` is malformed or holds a non-finite number raises
:class:`EeslamInputError` naming the file (with ``allow_missing=True`` it is skipped and named).

Rows are the (environment, method, variant) found: the paper's environments are shown as
``Env-1``…``Env-3``, any other world under its own name; a method with more than one variant in
the folder gets one row per variant, labelled ``<method> [<overrides> <key>]``. Map-quality
columns (Table 3) come from the scoring stage (``scores.json``, :mod:`eeslam.report.scoring`)
under the chosen reference and convention.
"""

from __future__ import annotations

import fnmatch
import json
import logging
import math
import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from eeslam.errors import EeslamInputError
from eeslam.identity import row_settings, settings_key, stored_settings
from eeslam.recording import DONE, METRICS, failure_reason, non_finite_fields
from eeslam.report.published import SCENARIOS
from eeslam.report.scoring import headline, read_scores

log = logging.getLogger(__name__)

PAPER_METHODS = ("MC", "FD", "DDS", "Ours")
#: Methods whose runs carry the two phases of Table 4's "Ours Explor" / "Ours Exploit" rows
#: (the paper's agent and its hierarchical variant, which keeps the paper's two phases).
PHASED_METHODS = ("Ours", "OursGoal")
REQUIRED = ("path_length_m", "time_s", "completeness", "cost_j_per_m2")
PHASE_KEYS = ("path_length_m", "time_s", "completeness", "cost_j_per_m2")
PHASE_ROWS = {"Explor": "explore", "Exploit": "exploit"}
STEP_LIMIT_ENDINGS = ("step_limit", "max_steps")
#: Default Table 3 convention (docs/ASSUMPTIONS.md, "Metrics"): the [0, 1] intensities, the only
#: one whose MSE scale matches the paper's column (0.30–0.81).
DEFAULT_CONVENTION = "unit"
_SEED = re.compile(r"^seed=(\d+)$")


@dataclass(frozen=True)
class RunRecord:
    """One finished run: its row (``scenario``, ``method`` label) and metrics with the chosen
    map scores merged in as ``mse``/``psnr_db``/``ssim``."""

    scenario: str
    method: str
    seed: int
    path: Path
    metrics: dict
    base_method: str = ""


@dataclass(frozen=True)
class ResultsSet:
    """Loaded runs and the folders that do not count (``(scenario, method, folder, reason)``)."""

    root: Path
    runs: tuple[RunRecord, ...]
    skipped: tuple[tuple[str, str, str, str], ...]
    scenarios: tuple[str, ...]
    methods: tuple[str, ...] = ()
    reference: str = "mc"
    convention: str = DEFAULT_CONVENTION
    registered: bool = False
    base_methods: dict[str, str] = field(default_factory=dict)


def scenario_of(env_name: str) -> str:
    """``"env1"``, ``"Env-1"``, ``"env_1"`` → ``"Env-1"``; any other world keeps its name."""
    key = env_name.lower().replace("-", "").replace("_", "")
    for s in SCENARIOS:
        if key == s.lower().replace("-", ""):
            return s
    return env_name


def _is_number(v: object) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool)


def _check_number(path: Path, name: str, v: object, allow_none: bool = False) -> None:
    if v is None and allow_none:
        return
    if not _is_number(v) or not math.isfinite(float(v)):  # type: ignore[arg-type]
        raise EeslamInputError(path, name, f"expected a finite number, got {v!r}")


def validate_metrics(path: Path, m: object, method: str) -> dict:
    """Check the fields the tables read; returns the dict or raises naming file and field."""
    if not isinstance(m, dict):
        raise EeslamInputError(path, "<root>", "metrics.json must hold a JSON object")
    for k in REQUIRED:
        if k not in m:
            raise EeslamInputError(path, k, "missing")
    for k in ("path_length_m", "time_s", "completeness"):
        _check_number(path, k, m[k])
    if not 0.0 <= float(m["completeness"]) <= 1.0:
        raise EeslamInputError(path, "completeness", f"must be a fraction in [0, 1], got "
                               f"{m['completeness']!r}")
    if not isinstance(m["cost_j_per_m2"], dict):
        raise EeslamInputError(path, "cost_j_per_m2", "must be an object {formula: J/m²}")
    bad = non_finite_fields(m)
    if bad:
        raise EeslamInputError(path, bad[0], "not a finite number")
    if method in PHASED_METHODS:
        _validate_phases(path, m.get("phases"))
    return m


def _validate_phases(path: Path, ph: object) -> None:
    if not isinstance(ph, dict) or "explore" not in ph or "exploit" not in ph:
        raise EeslamInputError(path, "phases", "a phased method's runs need phases.explore and "
                               "phases.exploit (null when a phase did not happen)")
    for name in ("explore", "exploit"):
        block = ph[name]
        if block is None:
            continue
        if not isinstance(block, dict):
            raise EeslamInputError(path, f"phases.{name}", "must be an object or null")
        for k in PHASE_KEYS:
            if k not in block:
                raise EeslamInputError(path, f"phases.{name}.{k}", "missing")


def _read_json(path: Path) -> object:
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise EeslamInputError(path, "file", "not UTF-8 text") from None
    except OSError as exc:
        raise EeslamInputError(path, "file", f"cannot read: {exc.strerror}") from None
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise EeslamInputError(path, f"line {exc.lineno}", f"invalid JSON: {exc.msg}") from None


@dataclass(frozen=True)
class _Found:
    path: Path
    rel: str
    env: str
    method: str
    variant: str
    variant_label: str
    seed: int
    metrics: dict | None
    problem: str | None


def _identity(rel: str, m: dict | None) -> tuple[str, str, str, str]:
    """``(env, method, row, variant label)`` of a run folder: from ``metrics.json`` where it says
    (``row`` = the run's ``row_key``: its settings less seed and world; :func:`_find` prefers the
    key of the stored ``config.yaml``), else from the folder (``env/method/variant/seed=k``, or
    the older ``env/method/seed=k`` without a variant level)."""
    run = (m or {}).get("run") if isinstance(m, dict) else None
    run = run if isinstance(run, dict) else {}
    parts = rel.split("/")
    has_variant = "variant" in run if run else len(parts) >= 4
    env_i, method_i = (-4, -3) if has_variant else (-3, -2)
    env = str(run.get("env") or (parts[env_i] if len(parts) >= -env_i else "?"))
    method = str(run.get("method") or (parts[method_i] if len(parts) >= -method_i else "?"))
    variant = str(run.get("row_key") or run.get("variant")
                  or (parts[-2] if has_variant and len(parts) >= 2 else ""))
    return env, method, variant, str(run.get("variant_label") or "")


def _find(root: Path, allow_missing: bool) -> list[_Found]:
    found = []
    for d in sorted(p for p in root.rglob("seed=*") if p.is_dir() and _SEED.match(p.name)):
        seed = int(_SEED.match(d.name).group(1))  # type: ignore[union-attr]
        rel = d.relative_to(root).as_posix()
        mpath = d / METRICS
        problem: str | None = None
        metrics: dict | None = None
        if not (d / DONE).is_file():
            reason = failure_reason(d)
            problem = f"failed: {reason}" if reason else "unfinished (no DONE)"
        else:
            try:
                if not mpath.is_file():
                    raise EeslamInputError(d, METRICS, "missing")
                raw = _read_json(mpath)
                method = _identity(rel, raw if isinstance(raw, dict) else None)[1]
                metrics = validate_metrics(mpath, raw, method)
            except EeslamInputError as exc:
                if not allow_missing:
                    raise
                problem = f"invalid: {exc}"
        if metrics is None and problem is None:
            continue
        env, method, variant, label = _identity(rel, metrics)
        stored = stored_settings(d / "config.yaml")  # the row: the settings the run was made with
        if stored is not None:
            variant = settings_key(row_settings(stored))
        found.append(_Found(d, rel, env, method, variant, label, seed, metrics, problem))
    return found


def _row_label(label: str) -> str:
    """A variant label less its world overrides (a row spans worlds)."""
    return ",".join(item for item in label.split(",")
                    if item and not item.startswith(("env.", "env=")))


def _labels(found: Iterable[_Found]) -> dict[tuple[str, str], str]:
    """Row label per (method, row key): the method alone when it has one row."""
    rows: dict[str, dict[str, str]] = {}
    for f in sorted(found, key=lambda f: f.rel):
        rows.setdefault(f.method, {}).setdefault(f.variant, _row_label(f.variant_label))
    out = {}
    for method, keys in rows.items():
        for variant, label in keys.items():
            if len(keys) == 1:
                out[(method, variant)] = method
            else:
                key = variant.rsplit(",", 1)[-1][:8] if variant else "legacy"
                out[(method, variant)] = f"{method} [{label + ' ' if label else ''}{key}]"
    return out


def _order(names: Iterable[str], first: tuple[str, ...]) -> tuple[str, ...]:
    names = set(names)
    return tuple([n for n in first if n in names] + sorted(names - set(first)))


def pooled_scenario(env_name: str, pools: Sequence[tuple[str, str]] = ()) -> str:
    """The row group of a world: the label of the first ``(glob, label)`` pool its name matches
    (``("gen_*", "generated")`` pools every generated plan into one row per method, its samples
    being plans × seeds), else :func:`scenario_of`."""
    for pattern, label in pools:
        if fnmatch.fnmatchcase(env_name, pattern):
            return label
    return scenario_of(env_name)


def load_results(root: str | Path, allow_missing: bool = False, reference: str = "mc",
                 convention: str = DEFAULT_CONVENTION, registered: bool = False,
                 pools: Sequence[tuple[str, str]] = ()) -> ResultsSet:
    """Every run under ``root`` (see the module docstring); ``pools`` groups worlds into one
    scenario (:func:`pooled_scenario`)."""
    root = Path(root)
    if not root.is_dir():
        raise EeslamInputError(root, "folder", "results folder not found")
    found = _find(root, allow_missing)
    if not any(f.metrics is not None for f in found) and not allow_missing:
        raise EeslamInputError(root, "folder", "no finished run (metrics.json + DONE) below it")
    scores = read_scores(root).get(reference, {})
    labels = _labels(found)
    runs, skipped = [], []
    for f in found:
        scenario, label = pooled_scenario(f.env, pools), labels[(f.method, f.variant)]
        if f.metrics is None:
            skipped.append((scenario, label, str(f.path), str(f.problem)))
            continue
        m = dict(f.metrics)
        entry = scores.get(f.rel)
        m.update(headline(entry, convention, registered))
        m["map_reference_run"] = (entry or {}).get("reference_run")
        runs.append(RunRecord(scenario, label, f.seed, f.path, m, f.method))
    scen = _order((r.scenario for r in runs), SCENARIOS) + tuple(
        sorted({s for s, _, _, _ in skipped} - {r.scenario for r in runs}))
    base = {r.method: r.base_method for r in runs}
    meths = sorted(set(base), key=lambda lab: (
        PAPER_METHODS.index(base[lab]) if base[lab] in PAPER_METHODS else len(PAPER_METHODS),
        lab))
    return ResultsSet(root, tuple(runs), tuple(skipped), scen, tuple(meths), reference,
                      convention, registered, base)


def _phase_value(m: dict, phase: str, quantity: str, cost_formula: str, exploit: str) -> object:
    block = (m.get("phases") or {}).get(phase)
    if block is None:
        return None
    cum = phase == "exploit" and exploit == "cumulative"
    if quantity == "completeness_pct":
        c = block["completeness"]
        return None if c is None else 100.0 * float(c)
    if quantity == "cost":
        costs = block["cumulative_cost_j_per_m2" if cum and "cumulative_cost_j_per_m2" in block
                      else "cost_j_per_m2"]
        return costs.get(cost_formula)
    key = f"cumulative_{quantity}" if cum and f"cumulative_{quantity}" in block else quantity
    return block.get(key)


def split_row(row: str) -> tuple[str, str]:
    """``"Ours/Explor"`` → ``("Ours", "explore")``; ``"FD"`` → ``("FD", "")``."""
    label, sep, phase = row.rpartition("/")
    if sep and phase in PHASE_ROWS:
        return label, PHASE_ROWS[phase]
    return row, ""


def row_values(rs: ResultsSet, scenario: str, row: str, quantity: str,
               cost_formula: str = "printed", exploit: str = "cumulative") -> np.ndarray | None:
    """Per-seed values of one table cell; ``None`` when the row has no run.

    ``row`` is a method label (``MC``, ``FD [..]``, any custom method) or ``<label>/Explor``,
    ``<label>/Exploit`` for a phased method; ``quantity`` is ``path_length_m``, ``time_s``,
    ``completeness_pct``, ``cost`` (under ``cost_formula``), ``mse``, ``psnr_db`` or ``ssim``.
    ``exploit="cumulative"`` reads the Exploit row as the whole run (start to end of
    exploitation), ``"phase"`` as the phase alone. Seeds whose value is null are left out.
    """
    method, phase = split_row(row)
    vals = []
    found = False
    for r in rs.runs:
        if r.scenario != scenario or r.method != method:
            continue
        found = True
        m = r.metrics
        v: object
        if phase:
            v = _phase_value(m, phase, quantity, cost_formula, exploit)
        elif quantity == "completeness_pct":
            v = 100.0 * float(m["completeness"])
        elif quantity == "cost":
            v = m["cost_j_per_m2"].get(cost_formula)
        else:
            v = m.get(quantity)
        if _is_number(v):
            vals.append(float(v))  # type: ignore[arg-type]
    if not found:
        return None
    return np.asarray(vals, dtype=np.float64)


def row_runs(rs: ResultsSet, scenario: str, method: str) -> list[RunRecord]:
    """The finished runs of one (scenario, method label)."""
    return [r for r in rs.runs if r.scenario == scenario and r.method == method]


def run_summary(runs: list[RunRecord]) -> dict[str, Any]:
    """Counts the status column reports: collisions and step-limit endings among ``runs``."""
    return {
        "n": len(runs),
        "collided": sum(bool(r.metrics.get("collided")) for r in runs),
        "step_limit": sum(str(r.metrics.get("termination")) in STEP_LIMIT_ENDINGS for r in runs),
    }
