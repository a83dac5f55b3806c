"""``eeslam-slam-bench``: run a SLAM backend on a real laser log and score it.

Example::

    eeslam-slam-bench --log ../shared/data/intel_lab/intel_scans_odom_abs_ts.json \\
        --relations ../shared/data/intel_lab/intel.relations --backend graph \\
        --reference ../shared/data/intel_lab/intel_scans_corrected_abs_ts.json

Prints one JSON object (relations metric, timing, optional evo APE, and the same figures of raw
odometry as the reference every backend must beat). ``--every 2`` feeds every 2nd scan (a
sparser log; few relations survive, so score it by APE against ``--reference``).
``--save-trajectory`` writes TUM (``evo_ape tum ref.tum est.tum`` reads it), ``--save-map`` a
PNG. Bad input: a message on stderr and exit status 2, no traceback.
"""

from __future__ import annotations

import argparse
import json
import logging
import sys
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from eeslam.datasets.carmen import read_laser_log
from eeslam.datasets.relations import read_relations
from eeslam.errors import EeslamInputError
from eeslam.metrics.tum import write_tum
from eeslam.paths import CONF_DIR
from eeslam.slam.log_runner import (
    LogRun,
    ape_vs_reference,
    finite_or_none,
    odometry_run,
    run_on_log,
    run_summary,
    score_relations,
    spec_for_log,
    write_map_png,
)

log = logging.getLogger(__name__)
_MISSING = object()


def build_backend(name: str, overrides: dict[str, Any] | None = None) -> Any:
    """Instantiate ``conf/slam/<name>.yaml`` (``graph`` or ``rbpf``) with ``overrides``
    (``{"loop_search.min_score": 2.0}``: dotted keys, each must exist in the YAML)."""
    from hydra.utils import instantiate
    from omegaconf import OmegaConf

    path = CONF_DIR / "slam" / f"{name}.yaml"
    node = OmegaConf.load(path)
    for key, value in (overrides or {}).items():  # dotted keys reach nested sections
        if OmegaConf.select(node, key, default=_MISSING) is _MISSING:
            raise EeslamInputError(str(path), key, "no such option")
        OmegaConf.update(node, key, value, merge=False)
    cfg = OmegaConf.to_container(node)
    assert isinstance(cfg, dict)
    for k in ("name", "method"):
        cfg.pop(k, None)
    return instantiate(cfg, _convert_="all")


def _parse_overrides(items: list[str]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for it in items:
        if "=" not in it:
            raise EeslamInputError(None, "--param", f"expected KEY=VALUE, got {it!r}")
        k, v = it.split("=", 1)
        out[k] = yaml.safe_load(v)
    return out


def _read_reference(path: str) -> tuple[np.ndarray, np.ndarray]:
    if path.lower().endswith(".json") or path.lower().endswith(".log"):
        ref = read_laser_log(path)
        return np.array([r.t_s for r in ref.records]), ref.odom_array()
    try:
        a = np.loadtxt(path, comments="#", ndmin=2)
    except (OSError, ValueError) as exc:
        raise EeslamInputError(path, "file", f"not a TUM trajectory ({exc})") from None
    if a.shape[1] != 8:
        raise EeslamInputError(path, "columns", f"TUM needs 8 columns, got {a.shape[1]}")
    yaw = 2.0 * np.arctan2(a[:, 6], a[:, 7])
    return a[:, 0], np.column_stack([a[:, 1], a[:, 2], yaw])


def run(args: argparse.Namespace) -> dict[str, Any]:
    """Run one benchmark from parsed arguments; returns the JSON dict."""
    lg = read_laser_log(args.log, skip_bad_lines=args.skip_bad_lines)
    rel = read_relations(args.relations, skip_bad_lines=args.skip_bad_lines)
    backend = build_backend(args.backend, _parse_overrides(args.param))
    res = float(getattr(backend, "res", args.resolution_m))
    spec = spec_for_log(lg, res, args.margin_m)
    runlog = run_on_log(backend, lg, spec, seed=args.seed, max_scans=args.max_scans,
                        every=args.every)
    odo = odometry_run(lg, args.max_scans, args.every)
    out: dict[str, Any] = {"backend": args.backend, "log": str(args.log),
                           "relations": str(args.relations)}
    out.update(_scores(runlog, rel, args))
    out["skipped_lines"] = int(lg.skipped_lines + rel.skipped_lines)
    for k in ("n_loop_closures", "n_loop_searches", "n_resamples", "n_diverged",
              "n_match_failures"):
        if hasattr(backend, k):
            out[k] = int(getattr(backend, k))
    ref = {f"odometry_{k}": v for k, v in _scores(odo, rel, args).items()
           if k.startswith(("trans_error", "rot_error", "ape_"))}
    out.update(ref)
    if args.save_trajectory:
        write_tum(args.save_trajectory, runlog.trajectory)
    if args.save_map:
        write_map_png(backend.occupancy(), args.save_map)
    return finite_or_none(out)


def _scores(run: LogRun, rel: Any, args: argparse.Namespace) -> dict[str, Any]:
    """Relations metric (``nan`` when no relation survives the subsampling) and, with
    ``--reference``, APE."""
    out: dict[str, Any]
    try:
        out = score_relations(run, rel, str(args.relations), args.match_tolerance_s,
                              args.time_offset_s)
    except EeslamInputError:
        if args.every == 1:
            raise
        out = {"relations_used": 0, "trans_error_mean_m": float("nan"), **run_summary(run)}
    if args.reference:
        t_ref, p_ref = _read_reference(str(args.reference))
        out.update(ape_vs_reference(run, t_ref, p_ref, args.match_tolerance_s))
    return out


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="eeslam-slam-bench", description=__doc__.split("\n")[0])
    p.add_argument("--log", required=True, help="CARMEN log or JSON scan dump")
    p.add_argument("--relations", required=True, help="Kümmerle et al. relations file")
    p.add_argument("--backend", required=True, choices=["graph", "rbpf"])
    p.add_argument("--reference", default=None, help="reference trajectory (JSON dump or TUM)")
    p.add_argument("--skip-bad-lines", action="store_true", help="skip and count bad lines")
    p.add_argument("--match-tolerance-s", type=float, default=0.01,
                   help="max |t_relation - t_scan| to pair a relation with a scan (s)")
    p.add_argument("--time-offset-s", type=float, default=0.0,
                   help="added to the log's timestamps before matching relations (s)")
    p.add_argument("--resolution-m", type=float, default=0.05,
                   help="map cell size when the backend does not set one (m)")
    p.add_argument("--margin-m", type=float, default=35.0, help="map margin around odometry (m)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--max-scans", type=int, default=None)
    p.add_argument("--param", action="append", default=[], metavar="KEY=VALUE",
                   help="override a backend config value (YAML syntax), repeatable")
    p.add_argument("--every", type=int, default=1,
                   help="feed every N-th scan (N >= 1; odometry spans the skipped ones)")
    p.add_argument("--save-trajectory", default=None,
                   help="write the estimate as TUM (t x y z qx qy qz qw), for evo_ape")
    p.add_argument("--save-map", default=None, help="write the final map as a PNG")
    return p


def main(argv: list[str] | None = None) -> int:
    logging.basicConfig(level=logging.WARNING, format="%(levelname)s %(name)s: %(message)s")
    args = parser().parse_args(argv)
    for a in ("log", "relations"):
        if not Path(getattr(args, a)).is_file():
            print(f"eeslam-slam-bench: {getattr(args, a)}: file not found", file=sys.stderr)
            return 2
    try:
        out = run(args)
    except EeslamInputError as exc:
        print(f"eeslam-slam-bench: {exc}", file=sys.stderr)
        return 2
    print(json.dumps(out, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
