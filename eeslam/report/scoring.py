"""The scoring stage: Table 3's map quality, computed after the runs (``eeslam-score``).

A run's own metrics need only itself; map quality compares *two* maps, so it is computed here,
afterwards, for every finished run under a results folder, against both references:

``mc``
    the map of the reference method's run (``MC``, the paper's protocol, §4.2) of the same
    experiment, the same environment settings and the same seed; the MC run is its own
    reference (MSE 0, PSNR ∞, SSIM 1, as the paper's MC rows);
``truth``
    the world's ground-truth map (``world.yaml``, written by every run on its own grid).

Every convention of :func:`eeslam.metrics.map_quality.map_quality_report` is kept. The result is
``<results>/scores.json``: for each run folder (relative path) the reference folder used, the
``DONE`` stamps of both (an entry is recomputed whenever either run was redone) and the scores.
Because only finished runs are read and every pair is recomputed from the files, the scores do
not depend on the order in which the runs ran. PSNR of identical maps is stored as ``null`` with
``identical: true`` (JSON has no infinity) and read back as ``inf``.
"""

from __future__ import annotations

import json
import logging
import math
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from eeslam.atomic import atomic_write_json
from eeslam.errors import EeslamInputError
from eeslam.identity import stored_settings
from eeslam.metrics.map_quality import map_quality_report
from eeslam.recording import DONE, METRICS, is_finished, read_map, read_metrics

log = logging.getLogger(__name__)

SCORES_FILE = "scores.json"
SCHEMA_VERSION = 1
REFERENCES = ("mc", "truth")
#: The settings that must agree between a run and its MC reference (same world, same robot).
SHARED_SETTINGS = ("env", "sim", "seed", "experiment_name")


@dataclass(frozen=True)
class FinishedRun:
    """A finished run folder; ``place``: the settings its reference must share."""

    path: Path
    rel: str
    method: str
    stamp: str
    place: str


def _done_stamp(run_dir: Path) -> str:
    try:
        return (run_dir / DONE).read_text(encoding="utf-8", errors="replace").strip()
    except OSError:
        return ""


def _place(run_dir: Path) -> str:
    """The canonical JSON of the settings a reference must share (from ``config.yaml``)."""
    raw = stored_settings(run_dir / "config.yaml", ignore=()) or {}
    shared = {k: raw.get(k) for k in SHARED_SETTINGS}
    return json.dumps(shared, sort_keys=True, default=str)


def _method(run_dir: Path) -> str:
    """The run's method (``run.method`` of its ``metrics.json``, else its folder's name); a
    finished run whose ``metrics.json`` is not UTF-8, not JSON or not an object is refused
    (:func:`eeslam.recording.read_metrics`), never scored under a guessed name."""
    if not (run_dir / METRICS).is_file():
        return run_dir.parent.parent.name
    run = read_metrics(run_dir).get("run")
    method = run.get("method") if isinstance(run, dict) else None
    return str(method or run_dir.parent.parent.name)


def finished_runs(results_dir: Path) -> list[FinishedRun]:
    """Every finished run folder under ``results_dir`` (sorted by relative path)."""
    out = []
    for mpath in sorted(Path(results_dir).rglob(METRICS)):
        d = mpath.parent
        if is_finished(d):
            out.append(FinishedRun(d, d.relative_to(results_dir).as_posix(), _method(d),
                                   _done_stamp(d), _place(d)))
    return out


def _plain_scores(report: dict[str, Any]) -> dict[str, Any]:
    """Map-quality report → JSON: PSNR of identical maps as ``null`` + ``identical``."""
    out: dict[str, Any] = {}
    for k, v in report.items():
        out[k] = None if isinstance(v, float) and math.isinf(v) else v
    out["identical"] = bool(report.get("mse_unit") == 0.0)
    return out


def score_pair(run: Path, reference_yaml: Path) -> dict[str, Any]:
    """Every convention of ``run``'s ``map.yaml`` against ``reference_yaml``."""
    return _plain_scores(map_quality_report(read_map(run / "map.yaml"), read_map(reference_yaml)))


def choose_reference(run: FinishedRun, candidates: Iterable[FinishedRun]) -> tuple[
        FinishedRun | None, list[str]]:
    """The reference-method run of ``run``'s place (first by folder name when several variants
    qualify; the others are returned so that the output names them)."""
    same = sorted((c for c in candidates if c.place == run.place), key=lambda c: c.rel)
    if not same:
        return None, []
    return same[0], [c.rel for c in same[1:]]


def _cached(old: dict[str, Any], key: str, ref_rel: str | None, stamps: tuple[str, str]) -> bool:
    entry = old.get(key)
    return (isinstance(entry, dict) and entry.get("reference_run") == ref_rel
            and tuple(entry.get("stamps") or ()) == stamps and "scores" in entry)


def _entry(run: FinishedRun, ref: FinishedRun | None, ref_yaml: Path | None, others: list[str],
           why_none: str, old: dict[str, Any], kind: str) -> dict[str, Any]:
    ref_rel = None if ref is None else ref.rel
    stamps = (run.stamp, "" if ref is None else ref.stamp)
    if ref_yaml is None:
        return {"reference_run": None, "reference": None, "reason": why_none}
    if _cached(old.get(kind, {}), run.rel, ref_rel, stamps):
        return dict(old[kind][run.rel])
    try:
        scores = score_pair(run.path, ref_yaml)
    except (EeslamInputError, OSError, ValueError) as exc:
        return {"reference_run": ref_rel, "reference": str(ref_yaml), "stamps": list(stamps),
                "reason": f"not scored: {exc}"}
    out = {"reference_run": ref_rel, "reference": str(ref_yaml), "stamps": list(stamps),
           "scores": scores}
    if others:
        out["other_candidates"] = others
    return out


def _iter_scored(runs: list[FinishedRun], reference_method: str, old: dict[str, Any]
                 ) -> Iterator[tuple[str, dict[str, Any]]]:
    refs = [r for r in runs if r.method == reference_method]
    for run in runs:
        ref: FinishedRun | None = run  # a reference run is its own, as the paper's MC rows
        others: list[str] = []
        if run.method != reference_method:
            ref, others = choose_reference(run, refs)
        mc = _entry(run, ref, None if ref is None else ref.path / "map.yaml", others,
                    f"no finished {reference_method} run of the same env, sim, seed and "
                    "experiment", old, "mc")
        world = run.path / "world.yaml"
        truth = _entry(run, run, world if world.is_file() else None, [],
                       "the run folder has no world.yaml (written since schema 2)", old, "truth")
        yield run.rel, {"mc": mc, "truth": truth}


def score_results(results_dir: str | Path, reference_method: str = "MC",
                  progress: Callable[[int, int], None] | None = None) -> Path:
    """Score every finished run under ``results_dir``; write and return ``scores.json``."""
    root = Path(results_dir)
    if not root.is_dir():
        raise EeslamInputError(root, "results_dir", "no such folder")
    path = root / SCORES_FILE
    old = _read_old(path, reference_method)
    runs = finished_runs(root)
    doc: dict[str, Any] = {"schema_version": SCHEMA_VERSION, "reference_method": reference_method,
                           "references": list(REFERENCES), "mc": {}, "truth": {}}
    for i, (rel, entry) in enumerate(_iter_scored(runs, reference_method, old)):
        doc["mc"][rel] = entry["mc"]
        doc["truth"][rel] = entry["truth"]
        if progress is not None:
            progress(i + 1, len(runs))
    atomic_write_json(path, doc)
    return path


def _read_old(path: Path, reference_method: str) -> dict[str, Any]:
    """A previous ``scores.json`` to reuse entries from (anything unreadable starts afresh)."""
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError):
        return {}
    ok = (isinstance(doc, dict) and doc.get("schema_version") == SCHEMA_VERSION
          and doc.get("reference_method") == reference_method)
    return doc if ok else {}


def read_scores(results_dir: str | Path) -> dict[str, Any]:
    """``scores.json`` of a results folder (``{}`` when there is none yet)."""
    path = Path(results_dir) / SCORES_FILE
    if not path.is_file():
        return {}
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except (UnicodeDecodeError, ValueError) as exc:
        raise EeslamInputError(path, "file", f"malformed scores file: {exc}") from None
    if not isinstance(doc, dict):
        raise EeslamInputError(path, "<root>", "must hold a JSON object")
    return doc


def headline(entry: dict[str, Any] | None, convention: str, registered: bool
             ) -> dict[str, float | None]:
    """``{"mse", "psnr_db", "ssim"}`` of one scores entry under a convention (PSNR of identical
    maps is ``inf``); all ``None`` when the entry has no scores."""
    scores = (entry or {}).get("scores")
    if not isinstance(scores, dict):
        return {"mse": None, "psnr_db": None, "ssim": None}
    suffix = "_registered" if registered else ""
    out: dict[str, float | None] = {}
    for q in ("mse", "psnr_db", "ssim"):
        v = scores.get(f"{q}_{convention}{suffix}")
        if q == "psnr_db" and v is None and scores.get(f"mse_{convention}{suffix}") == 0.0:
            v = math.inf
        out[q] = None if v is None else float(v)
    return out
