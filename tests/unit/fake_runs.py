"""Synthetic finished run folders (the harness's layout) for the tables and the CI gate tests.

``write_run`` writes ``config.yaml`` (the settings scoring matches references on),
``metrics.json`` with its ``run`` block, and ``DONE`` (or ``FAILED``); ``write_scores`` writes a
``scores.json`` whose entries the scoring stage keeps (same reference run, same ``DONE`` stamps),
so a test can set Table 3's numbers without drawing maps.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import yaml

from eeslam.report.scoring import REFERENCES, SCHEMA_VERSION, choose_reference, finished_runs


def write_run(root: Path, env: str, method: str, seed: int, metrics: dict[str, Any],
              variant: str = "v0", label: str = "", done: bool = True,
              failed: str | None = None, experiment: str = "ci") -> Path:
    d = root / env / method / variant / f"seed={seed}"
    d.mkdir(parents=True)
    (d / "config.yaml").write_text(yaml.safe_dump(
        {"env": {"name": env}, "sim": {}, "seed": seed, "experiment_name": experiment,
         "agent": {"name": method, "variant": variant}}))
    body = dict(metrics)
    body.setdefault("run", {})
    body["run"] = {"experiment": experiment, "env": env, "method": method, "seed": seed,
                   "variant": variant, "variant_label": label, **body["run"]}
    (d / "metrics.json").write_text(json.dumps(body), encoding="utf-8")
    if done:
        (d / "DONE").write_text(f"{seed}.{hash(d) % 1000}\n")
    if failed is not None:
        (d / "FAILED").write_text(failed + "\n")
    return d


def write_scores(root: Path, values: dict[str, dict[str, float]]) -> None:
    """``values[rel] = {"mse": .., "psnr_db": .., "ssim": ..}`` (unit convention, MC reference)
    for finished runs (relative folder names); other runs get no scores."""
    runs = finished_runs(root)
    refs = [r for r in runs if r.method == "MC"]
    doc: dict[str, Any] = {"schema_version": SCHEMA_VERSION, "reference_method": "MC",
                           "references": list(REFERENCES), "mc": {}, "truth": {}}
    for run in runs:
        if run.rel not in values:
            continue
        ref = run if run.method == "MC" else choose_reference(run, refs)[0]
        if ref is None:  # no MC run of that env and seed: nothing to score against
            continue
        v = values[run.rel]
        scores = {"mse_unit": v["mse"], "psnr_db_unit": v["psnr_db"], "ssim_unit": v["ssim"]}
        doc["mc"][run.rel] = {"reference_run": ref.rel, "stamps": [run.stamp, ref.stamp],
                              "scores": scores}
    (root / "scores.json").write_text(json.dumps(doc))
