"""``eeslam-check RESULTS_DIR [--thresholds FILE]``: the CI regression gate.

Reads every finished run under ``RESULTS_DIR`` (``<env>/<method>/<variant>/seed=<k>/``, with the
map scores of ``scores.json``, computed first when missing or stale) and the bounds of
``conf/thresholds.yaml``; exits 1 naming *every* violated bound and every failed run, 0 when all
hold, 2 on bad input (a missing or malformed file, a non-finite number). The thresholds file::

    experiments:
      ci:                         # the experiment name (run.experiment in metrics.json)
        "*":                      # any environment
          "*":                    # any method
            collided: {max: 0}    # a bool counts as 0/1
        env1:
          MC:
            completeness: {min: 0.9}
            cost_j_per_m2.printed: {max: 40.0}   # dotted path into metrics.json

Every (env, method) named explicitly must have at least one finished run (a run that silently
failed must not pass the gate). A bound on a metric that is ``null`` in a run is a violation.
Any experiment with a section in the file is checked; a ``"*"`` section applies to experiments
without one. ``ssim``/``mse``/``psnr_db`` are the scores against the MC reference in the [0, 1]
convention; every other score is at ``scores.<mc|truth>.<name>`` (e.g.
``scores.truth.ssim_map_server``).
"""

from __future__ import annotations

import math
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from eeslam.cli.argtypes import OneLineParser
from eeslam.errors import EeslamInputError
from eeslam.paths import CONF_DIR
from eeslam.report.results import load_results
from eeslam.report.scoring import read_scores, score_results
from eeslam.world import yaml12

DEFAULT_THRESHOLDS = CONF_DIR / "thresholds.yaml"
WILDCARD = "*"


@dataclass(frozen=True)
class Violation:
    """One bound that a run (or the results as a whole) does not meet."""

    where: str
    metric: str
    bound: str
    value: object

    def __str__(self) -> str:
        return f"{self.where}: {self.metric} = {self.value} violates {self.bound}"


@dataclass(frozen=True)
class RunMetrics:
    """A finished run's identity and metrics."""

    env: str
    method: str
    seed: int
    path: Path
    metrics: Mapping[str, Any]


def load_thresholds(path: Path) -> dict[str, Any]:
    """Parse the thresholds file; raises :class:`EeslamInputError` naming the bad field."""
    try:
        doc = yaml12.safe_load(Path(path).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as exc:
        raise EeslamInputError(path, "file", f"cannot read: {' '.join(str(exc).split())}") \
            from None
    if not isinstance(doc, dict) or not isinstance(doc.get("experiments"), dict):
        raise EeslamInputError(path, "experiments", "missing or not a mapping")
    for exp, envs in doc["experiments"].items():
        for env, methods in (envs or {}).items():
            for method, bounds in (methods or {}).items():
                for metric, bound in (bounds or {}).items():
                    field = f"experiments.{exp}.{env}.{method}.{metric}"
                    if not isinstance(bound, dict) or not set(bound) <= {"min", "max"} or not bound:
                        raise EeslamInputError(path, field, "must be {min: x} and/or {max: y}")
                    for k, v in bound.items():
                        if (not isinstance(v, int | float) or isinstance(v, bool)
                                or not math.isfinite(float(v))):
                            raise EeslamInputError(path, f"{field}.{k}",
                                                   f"not a finite number: {v!r}")
    return doc


def read_runs(results_dir: Path) -> tuple[list[RunMetrics], list[str]]:
    """Every finished run under ``results_dir`` (map scores merged in) and the folders that
    failed or never finished (``"<folder>: <reason>"``)."""
    score_results(results_dir)
    rs = load_results(results_dir, allow_missing=False)
    scores = read_scores(results_dir)
    runs = []
    for r in rs.runs:
        m = dict(r.metrics)
        rel = r.path.relative_to(results_dir).as_posix()
        m["scores"] = {ref: (scores.get(ref, {}).get(rel) or {}).get("scores") or {}
                       for ref in ("mc", "truth")}
        run = m.get("run") or {}
        runs.append(RunMetrics(str(run.get("env", r.scenario)), r.base_method or r.method,
                               r.seed, r.path, m))
    problems = [f"{folder}: {why}" for _, _, folder, why in rs.skipped]
    return runs, problems


def metric_value(metrics: Mapping[str, Any], dotted: str) -> object:
    """``metrics["a"]["b"]`` for ``"a.b"``; ``None`` where a key is missing."""
    node: object = metrics
    for part in dotted.split("."):
        if not isinstance(node, Mapping) or part not in node:
            return None
        node = node[part]
    return node


def _bounds_for(exp_node: Mapping[str, Any], env: str, method: str) -> dict[str, dict]:
    out: dict[str, dict] = {}
    for e in (WILDCARD, env):
        for m in (WILDCARD, method):
            out.update((exp_node.get(e) or {}).get(m) or {})
    return out


def _check_bound(value: object, bound: Mapping[str, float]) -> str | None:
    if isinstance(value, bool):
        value = int(value)
    if not isinstance(value, int | float) or not math.isfinite(float(value)):
        return " and ".join(f"{k} {v}" for k, v in bound.items())
    if "min" in bound and float(value) < float(bound["min"]):
        return f"min {bound['min']}"
    if "max" in bound and float(value) > float(bound["max"]):
        return f"max {bound['max']}"
    return None


def check_results(results_dir: Path, thresholds: Mapping[str, Any],
                  experiment: str | None = None) -> list[Violation]:
    """Every violated bound of the runs under ``results_dir`` (an experiment folder)."""
    return check_runs(*read_runs(results_dir), results_dir, thresholds, experiment)


def check_runs(runs: Sequence[RunMetrics], problems: Sequence[str], results_dir: Path,
               thresholds: Mapping[str, Any], experiment: str | None = None
               ) -> list[Violation]:
    """Every violated bound of runs already read (:func:`read_runs`)."""
    exp = experiment or (str(runs[0].metrics.get("run", {}).get("experiment"))
                         if runs else Path(results_dir).name)
    exps = thresholds["experiments"]
    if exp not in exps and WILDCARD not in exps:
        raise EeslamInputError(None, f"experiments.{exp}",
                               f"no thresholds for experiment {exp!r} (have {sorted(exps)}; "
                               f"add a section for it or a \"*\" one)")
    exp_node = exps.get(exp, exps.get(WILDCARD)) or {}
    violations = [Violation(p.split(": ", 1)[0], "run", "finished", p.split(": ", 1)[-1])
                  for p in problems]
    for env, methods in exp_node.items():
        for method in methods or {}:
            if WILDCARD in (env, method):
                continue
            if not any(r.env == env and r.method == method for r in runs):
                violations.append(Violation(f"{exp}/{env}/{method}", "finished runs",
                                            "at least 1", 0))
    for r in runs:
        for metric, bound in sorted(_bounds_for(exp_node, r.env, r.method).items()):
            value = metric_value(r.metrics, metric)
            broken = _check_bound(value, bound)
            if broken is not None:
                violations.append(Violation(f"{exp}/{r.env}/{r.method}/seed={r.seed}", metric,
                                            broken, value))
    return violations


def main(argv: Sequence[str] | None = None) -> int:
    """Console entry point; returns the exit code (0 ok, 1 violations, 2 bad input)."""
    parser = OneLineParser(prog="eeslam-check", description=__doc__.split("\n")[0])
    parser.add_argument("results_dir", type=Path, help="an experiment folder, e.g. results/ci")
    parser.add_argument("--thresholds", type=Path, default=DEFAULT_THRESHOLDS)
    parser.add_argument("--experiment", default=None,
                        help="thresholds section (default: the runs' experiment name)")
    args = parser.parse_args(argv)
    try:
        if not args.results_dir.is_dir():
            raise EeslamInputError(args.results_dir, "results_dir", "no such folder")
        thresholds = load_thresholds(args.thresholds)
        runs, problems = read_runs(args.results_dir)  # scores and reads every run once
        violations = check_runs(runs, problems, args.results_dir, thresholds, args.experiment)
    except EeslamInputError as exc:
        print(f"eeslam-check: error: {exc}", file=sys.stderr)
        return 2
    n_runs = len(runs)
    if violations:
        print(f"eeslam-check: {len(violations)} violated bound(s) in {n_runs} run(s):")
        for v in violations:
            print(f"  FAIL {v}")
        return 1
    print(f"eeslam-check: all bounds hold ({n_runs} run(s), {args.thresholds})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
