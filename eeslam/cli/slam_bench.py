"""``eeslam-slam-bench``: run a SLAM backend on a real laser log and score it.

Example::

    eeslam-slam-bench --log ../shared/data/intel_lab/intel_scans_odom_abs_ts.json \\
        --relations ../shared/data/intel_lab/intel.relations --backend graph \\
        --reference ../shared/data/intel_lab/intel_scans_corrected_abs_ts.json

Prints one JSON object (relations metric, timing, optional evo APE, and the same figures of raw
odometry as the reference every backend must beat). ``--every 2`` feeds every 2nd scan (a
sparser log; few relations survive, so score it by APE against ``--reference``).
``--laser-pose auto`` estimates the laser's mounting in the odometry frame from the log itself
(:mod:`eeslam.slam.calibration`; ``X,Y,YAW_DEG`` gives it, ``none``, the default, takes the
laser to be at the odometry frame's origin); the estimate, trajectories and odometry reference
are then the laser's. ``--save-trajectory`` writes TUM (``evo_ape tum ref.tum est.tum`` reads
it), ``--save-map`` a PNG of the final map. A tqdm bar on stderr counts the scans fed (shown
on a terminal; ``--progress``/``--no-progress`` force it on or off). Bad input: a message on
stderr and exit status 2, no traceback.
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

from eeslam.cli.argtypes import OneLineParser, number
from eeslam.config_rules import SLAM_RULES, check_finite, check_grid_cells, check_rules
from eeslam.datasets.carmen import read_laser_log
from eeslam.datasets.relations import read_relations
from eeslam.errors import EeslamInputError
from eeslam.metrics.tum import read_tum, write_tum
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
    subsample,
    write_map_png,
)
from eeslam.world import yaml12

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
    check_finite({"slam": cfg})  # the same ranges as eeslam-run's slam group
    check_rules({"slam": cfg}, SLAM_RULES)
    return instantiate(cfg, _convert_="all")


def _parse_overrides(items: list[str]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for it in items:
        if "=" not in it:
            raise EeslamInputError(None, "--param", f"expected KEY=VALUE, got {it!r}")
        k, v = it.split("=", 1)
        try:
            out[k] = yaml12.safe_load(v)
        except yaml.YAMLError as exc:  # a !!python tag included: plain values only
            raise EeslamInputError(None, "--param", f"{k}: not a plain YAML value ("
                                   f"{' '.join(str(exc).split())[:120]})") from None
    return out


def _read_reference(path: str) -> tuple[np.ndarray, np.ndarray]:
    if path.lower().endswith(".json") or path.lower().endswith(".log"):
        ref = read_laser_log(path)
        return np.array([r.t_s for r in ref.records]), ref.odom_array()
    a = read_tum(path)  # evo's reader; "line N" names a malformed row
    return a[:, 0], a[:, 1:]


class _Progress:
    """``backend`` with a tqdm bar that ticks on every scan :func:`run_on_log` feeds it (the
    bar's cost, ~1 µs a scan, is inside the timed loop)."""

    def __init__(self, backend: Any, total: int, enabled: bool | None) -> None:
        from tqdm.auto import tqdm

        self._backend = backend
        self._bar = tqdm(total=total, unit="scan", desc="slam", file=sys.stderr,
                         disable=None if enabled is None else not enabled)

    def update(self, inp: Any) -> Any:
        out = self._backend.update(inp)
        self._bar.update(1)
        return out

    def close(self) -> None:
        self._bar.close()

    def __getattr__(self, name: str) -> Any:
        return getattr(self._backend, name)


def _checked_spec(lg: Any, res: float, args: argparse.Namespace) -> Any:
    """The map grid of the log, refused before allocation when it would be too large (an
    odometry jump of 1e7 m), and the log refused when fewer than 2 scans would be fed."""
    n_fed = len(lg.records[: args.max_scans][:: args.every])
    if n_fed < 2:
        raise EeslamInputError(args.log, "scans", f"{n_fed} laser scan(s) to feed (after "
                               "--max-scans/--every); a run needs at least 2")
    spec = spec_for_log(lg, res, args.margin_m)
    check_grid_cells(spec.nx, spec.ny, f"odometry extent ({spec.width_m:.4g} x "
                     f"{spec.height_m:.4g} m at {res:g} m)", args.log)
    return spec


def _laser_pose(text: str) -> np.ndarray | str | None:
    """``--laser-pose``: ``none``, ``auto`` or ``X,Y,YAW_DEG`` (metres, degrees)."""
    if text in ("none", "auto"):
        return None if text == "none" else text
    parts = text.split(",")
    try:
        x, y, yaw = (float(v) for v in parts)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected none, auto or X,Y,YAW_DEG, got {text!r}") from None
    if not all(np.isfinite([x, y, yaw])):
        raise argparse.ArgumentTypeError(f"not finite: {text!r}")
    return np.array([x, y, np.radians(yaw)])


def _resolve_laser_pose(args: argparse.Namespace, lg: Any, spec: Any
                        ) -> tuple[np.ndarray | None, dict[str, Any]]:
    """The laser pose to use and its JSON fields (``auto``: the log's own calibration)."""
    lp = args.laser_pose
    if lp is None:
        return None, {}
    if isinstance(lp, str):
        from eeslam.slam.calibration import PRIOR_FREE_GRAPH, calibrate_laser_pose

        try:
            cal = calibrate_laser_pose(build_backend("graph", PRIOR_FREE_GRAPH), lg, spec,
                                       every=args.every, max_scans=args.max_scans)
        except ValueError as exc:
            raise EeslamInputError(args.log, "laser_pose", str(exc)) from None
        return cal.laser_pose, {"laser_pose": "auto", "laser_calibration": cal.summary()}
    return lp, {"laser_pose": [float(lp[0]), float(lp[1]), float(np.degrees(lp[2]))]}


def run(args: argparse.Namespace) -> dict[str, Any]:
    """Run one benchmark from parsed arguments; returns the JSON dict."""
    lg = read_laser_log(args.log, skip_bad_lines=args.skip_bad_lines)
    rel = read_relations(args.relations, skip_bad_lines=args.skip_bad_lines)
    backend = build_backend(args.backend, _parse_overrides(args.param))
    res = float(getattr(backend, "res", args.resolution_m))
    spec = _checked_spec(lg, res, args)
    laser_pose, laser_fields = _resolve_laser_pose(args, lg, spec)
    fed = _Progress(backend, len(subsample(lg, args.every, args.max_scans)), args.progress)
    try:
        runlog = run_on_log(fed, lg, spec, seed=args.seed, max_scans=args.max_scans,
                            every=args.every, laser_pose=laser_pose)
    finally:
        fed.close()
    odo = odometry_run(lg, args.max_scans, args.every, laser_pose)
    out: dict[str, Any] = {"backend": args.backend, "log": str(args.log),
                           "relations": str(args.relations), **laser_fields}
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
    p = OneLineParser(prog="eeslam-slam-bench", description=__doc__.split("\n")[0])
    p.add_argument("--log", required=True, help="CARMEN log or JSON scan dump")
    p.add_argument("--relations", required=True, help="Kümmerle et al. relations file")
    p.add_argument("--backend", required=True, choices=["graph", "rbpf"])
    p.add_argument("--reference", default=None, help="reference trajectory (JSON dump or TUM)")
    p.add_argument("--skip-bad-lines", action="store_true", help="skip and count bad lines")
    p.add_argument("--match-tolerance-s", type=number(0.0, 1e6), default=0.01,
                   help="max |t_relation - t_scan| to pair a relation with a scan (s)")
    p.add_argument("--time-offset-s", type=number(-1e12, 1e12), default=0.0,
                   help="added to the log's timestamps before matching relations (s)")
    p.add_argument("--resolution-m", type=number(0.01, 1.0), default=0.05,
                   help="map cell size when the backend does not set one (m)")
    p.add_argument("--margin-m", type=number(0.0, 1000.0), default=35.0,
                   help="map margin around odometry (m)")
    p.add_argument("--seed", type=number(0, 2**32 - 1, integer=True), default=0)
    p.add_argument("--max-scans", type=number(1, 1e12, integer=True), default=None,
                   help="feed only the first N scans (N >= 1; default: all)")
    p.add_argument("--param", action="append", default=[], metavar="KEY=VALUE",
                   help="override a backend config value (YAML syntax), repeatable")
    p.add_argument("--every", type=number(1, 1e9, integer=True), default=1,
                   help="feed every N-th scan (N >= 1; odometry spans the skipped ones)")
    p.add_argument("--laser-pose", type=_laser_pose, default=None, metavar="none|auto|X,Y,YAW_DEG",
                   help="the laser's pose in the odometry frame: none (at its origin, the "
                   "default), auto (estimated from the log, no ground truth) or given")
    p.add_argument("--save-trajectory", default=None,
                   help="write the estimate as TUM (t x y z qx qy qz qw), for evo_ape")
    p.add_argument("--save-map", default=None, help="write the final map as a PNG")
    p.add_argument("--progress", action=argparse.BooleanOptionalAction, default=None,
                   help="tqdm bar of the scans fed on stderr (default: on a terminal only)")
    return p


def main(argv: list[str] | None = None) -> int:
    logging.basicConfig(level=logging.WARNING, format="%(levelname)s %(name)s: %(message)s")
    try:
        args = parser().parse_args(argv)
    except SystemExit as exc:  # --help (0) or a bad argument (2, one line printed)
        return int(exc.code or 0)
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
