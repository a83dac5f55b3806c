"""SLAM benchmark: Intel figures of both backends (the full log and every 2nd scan; each beside
raw odometry on the same scans, with a map PNG; every 3rd and 4th scan as a sparser check; each
once with the log as given and once with the laser's mounting estimated from the same scans,
``*_laser_calibrated``, and graph SLAM's calibrated figures over nine sub-millimetre changes of
the mount, ``intel_graph_every_*_perturbed``: how much a figure is the draw), GTSAM solves of
standard pose graphs, per-scan update rates in simulated Env-3, and branch and bound vs brute-
force matching.

``run() -> dict`` writes ``results/bench/slam.json`` atomically. ``ratio_vs_reference`` is the
speed-up of branch-and-bound loop-closure matching over the brute-force correlative matcher
(``levels = 1``) on the same queries, measured in the same run (equal scores are asserted).
"""

from __future__ import annotations

import functools
import json
import logging
import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from eeslam.atomic import atomic_write_json
from eeslam.paths import REPO_ROOT, shared_data_path

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class _IntelInputs:
    """The Intel log, its corrected poses (times, poses), relations and map grid."""

    log: Any
    corrected: Any
    t_ref_s: np.ndarray
    p_ref: np.ndarray
    relations: Any
    relations_path: Path
    spec: Any


@functools.cache
def _intel_inputs() -> _IntelInputs:
    from eeslam.datasets.carmen import read_laser_log
    from eeslam.datasets.relations import read_relations
    from eeslam.slam.log_runner import spec_for_log

    d = shared_data_path("intel_lab")
    lg = read_laser_log(d / "intel_scans_odom_abs_ts.json")
    ref = read_laser_log(d / "intel_scans_corrected_abs_ts.json")
    return _IntelInputs(lg, ref, np.array([r.t_s for r in ref.records]), ref.odom_array(),
                        read_relations(d / "intel.relations"), d / "intel.relations",
                        spec_for_log(lg, 0.05, 35.0))


@functools.cache
def _warm_up(backend: str) -> None:
    """100 Intel scans through a throw-away backend, once per backend and process: numba
    compiles (or loads its cache) outside every timed run."""
    from eeslam.cli.slam_bench import build_backend
    from eeslam.slam.log_runner import run_on_log

    inp = _intel_inputs()
    run_on_log(build_backend(backend), inp.log, inp.spec, max_scans=100)


def _intel(backend: str, max_scans: int | None, every: int = 1,
           map_png: Path | None = None, laser_pose: np.ndarray | None = None) -> dict[str, Any]:
    """One backend on the Intel log (every ``every``-th scan): relations error (``nan`` when
    none survives the subsampling), APE against the corrected poses, scans/s, CPU s; raw
    odometry's error and APE on the same scans as the reference; the map as a PNG. With
    ``laser_pose`` the odometry increments are the laser's (``run_on_log``), the reference
    odometry too."""
    from eeslam.cli.slam_bench import build_backend
    from eeslam.errors import EeslamInputError
    from eeslam.slam.log_runner import (
        ape_vs_reference,
        odometry_run,
        run_on_log,
        run_summary,
        score_relations,
        write_map_png,
    )

    inp = _intel_inputs()
    lg, ref, spec = inp.log, inp.corrected, inp.spec
    _warm_up(backend)
    slam = build_backend(backend)
    run = run_on_log(slam, lg, spec, max_scans=max_scans, every=every, laser_pose=laser_pose)

    def score(r: Any) -> dict[str, Any]:
        try:
            out = score_relations(r, inp.relations, str(inp.relations_path), 0.01)
        except EeslamInputError:  # no relation left after subsampling
            out = {"relations_used": 0, "trans_error_mean_m": float("nan"), **run_summary(r)}
        out.update(ape_vs_reference(r, inp.t_ref_s, inp.p_ref))
        return out

    out = score(run)
    for k in ("n_loop_closures", "n_loop_searches", "n_loop_skipped", "n_global_searches",
              "n_global_closures", "n_diverged", "n_resamples", "n_seed_searches",
              "n_match_failures"):
        if hasattr(slam, k):
            out[k] = int(getattr(slam, k))
    odo = score(odometry_run(lg, max_scans, every, laser_pose))
    gm = score(odometry_run(ref, max_scans, every))  # the dataset's GMapping-corrected poses
    out["reference"] = ("raw odometry and the dataset's GMapping-corrected poses, on the same "
                        "scans")
    out.update({f"odometry_{k}": odo[k] for k in ("trans_error_mean_m", "ape_rmse_m")})
    out["corrected_poses_trans_error_mean_m"] = gm["trans_error_mean_m"]
    out["ape_ratio_vs_odometry"] = out["ape_rmse_m"] / odo["ape_rmse_m"]
    if map_png is not None:
        write_map_png(slam.occupancy(), map_png)
        out["map_png"] = str(map_png.relative_to(REPO_ROOT) if map_png.is_relative_to(REPO_ROOT)
                             else map_png)
    return out


def _intel_laser_calibration(max_scans: int | None, every: int) -> Any:
    """The laser's mounting estimated from the fed Intel scans alone (no ground truth;
    :mod:`eeslam.slam.calibration`)."""
    from eeslam.cli.slam_bench import build_backend
    from eeslam.slam.calibration import PRIOR_FREE_GRAPH, calibrate_laser_pose

    inp = _intel_inputs()
    return calibrate_laser_pose(build_backend("graph", PRIOR_FREE_GRAPH), inp.log, inp.spec,
                                every, max_scans)


def _intel_perturbed(max_scans: int | None, every: int, laser_pose: np.ndarray,
                     n_each_side: int = 4, step_m: float = 1e-4) -> dict[str, Any]:
    """How much graph SLAM's Intel figures depend on the draw: the calibrated run repeated with
    the mount's x moved by ``k · step_m`` (k = −n … n; 0.1 mm steps, far below what the
    calibration can resolve): relations error and APE per run, their median and maximum."""
    from eeslam.cli.slam_bench import build_backend
    from eeslam.slam.log_runner import ape_vs_reference, run_on_log, score_relations

    inp = _intel_inputs()
    errs, apes = [], []
    for k in range(-n_each_side, n_each_side + 1):
        lp = np.asarray(laser_pose, dtype=np.float64) + [k * step_m, 0.0, 0.0]
        run = run_on_log(build_backend("graph"), inp.log, inp.spec, max_scans=max_scans,
                         every=every, laser_pose=lp)
        apes.append(float(ape_vs_reference(run, inp.t_ref_s, inp.p_ref)["ape_rmse_m"]))
        if every == 1:
            errs.append(float(score_relations(run, inp.relations, str(inp.relations_path),
                                              0.01)["trans_error_mean_m"]))
    out: dict[str, Any] = {"mount_x_steps_m": step_m, "runs": len(apes), "ape_rmse_m": apes,
                           "ape_rmse_median_m": float(np.median(apes)),
                           "ape_rmse_max_m": float(max(apes))}
    if errs:
        out.update(trans_error_mean_m=errs, trans_error_median_m=float(np.median(errs)),
                   trans_error_max_m=float(max(errs)))
    return out


def _g2o() -> dict[str, Any]:
    from eeslam.datasets.g2o import read_g2o
    from eeslam.slam.pose_graph import solve_g2o

    files = {"intel": shared_data_path("intel_lab", "intel.g2o"),
             "manhattan_m3500": shared_data_path("pose_graphs_2d", "manhattan.g2o"),
             "city10000": shared_data_path("pose_graphs_2d", "city10000.g2o")}
    out: dict[str, Any] = {}
    for name, f in files.items():
        if f.is_file():
            st = solve_g2o(read_g2o(f))
            out[name] = {"vertices": st.n_vertices, "edges": st.n_edges,
                         "chi2_initial": st.chi2_initial, "chi2_final": st.chi2_final,
                         "solve_s": st.solve_s, "solver": "gtsam LevenbergMarquardt"}
    return out


def _env3_inputs(n_steps: int, seed: int) -> tuple[Any, list[Any]]:
    from eeslam.sim.simulator import SimConfig, Simulator
    from eeslam.world.load import plan_world

    world = plan_world("env3")
    sim = Simulator(world, SimConfig())
    rng = np.random.default_rng(seed)
    step = sim.reset(world.start, rng)
    steps = [step]
    ang = step.scan.angles_rad
    front = (np.abs((ang + np.pi) % (2 * np.pi) - np.pi) < math.radians(35))
    turn = 1.0
    for _ in range(n_steps - 1):
        clear = float(np.min(step.scan.ranges_m[front])) > 0.45
        if not clear and rng.random() < 0.05:
            turn = -turn
        step = sim.step(np.array([1.0, 0.0]) if clear else np.array([0.0, turn]))
        steps.append(step)
    return world, steps


def _env3_rates(n_steps: int = 300, seed: int = 0) -> dict[str, Any]:
    """Per-scan update rates and final errors in Env-3 at the simulator's 5 Hz and with 1 Hz
    scans (every 5th step, the odometry increment spanning the skipped ones), beside raw
    odometry's final error."""
    from eeslam.cli.slam_bench import build_backend
    from eeslam.geometry import se2_between
    from eeslam.slam.base import SlamInput
    from eeslam.types import Pose2D

    world, steps = _env3_inputs(n_steps, seed)
    out: dict[str, Any] = {"env3_steps": len(steps)}
    true = np.array([s.pose_true.as_array()[:2] for s in steps])
    odo = np.array([s.pose_odom.as_array() for s in steps])
    for every, tag in ((1, ""), (5, "_1hz")):
        idx = np.arange(0, len(steps), every)
        out[f"odometry_env3{tag}_final_error_m"] = float(np.hypot(*(odo[idx[-1], :2]
                                                                   - true[idx[-1]])))
        for name in ("graph", "rbpf"):
            slam = build_backend(name)
            slam.reset(world.spec, steps[0].pose_odom, np.random.default_rng(seed))
            t0 = time.perf_counter()
            for j, i in enumerate(idx):
                s = steps[i]
                d = s.odom_delta if every == 1 or j == 0 else Pose2D.from_array(
                    se2_between(odo[idx[j - 1]], odo[i]))
                slam.update(SlamInput(d, s.scan, s.t_s))
            wall = time.perf_counter() - t0
            est = slam.trajectory()[:, 1:3]
            err = np.hypot(*(est - true[idx]).T)
            out[f"{name}{tag}_scans_per_s"] = len(idx) / wall
            out[f"{name}_env3{tag}_final_error_m"] = float(err[-1])
            out[f"{name}_env3{tag}_mean_error_m"] = float(err.mean())
    return out


def _bnb_vs_brute(n_queries: int = 6) -> dict[str, Any]:
    from eeslam.geometry import se2_compose
    from eeslam.slam.probability_grid import ProbabilityGrid
    from eeslam.slam.scan_matching import branch_and_bound, precompute_pyramid
    from eeslam.slam.scan_points import scan_to_points, transform_points
    from eeslam.slam.synthetic import make_sequence

    _, truth, _, scans = make_sequence(np.random.default_rng(0), laps=0.4)
    g = ProbabilityGrid(0.05, truth[0, :2], 5.0, 0.55, 0.49)
    for s, p in zip(scans[:25], truth[:25]):
        h, m = scan_to_points(s, 30.0, 5.0)
        g.insert(p[:2], transform_points(p, np.vstack([h, m])),
                 np.r_[np.ones(len(h), bool), np.zeros(len(m), bool)])
    prob = g.probability()
    pyr, pad = precompute_pyramid(prob, 7, g.p_min)
    pyr1, pad1 = precompute_pyramid(prob, 1, g.p_min)
    t_b = t_f = 0.0
    for k in range(n_queries):
        h, _ = scan_to_points(scans[5 + 3 * k], 30.0, 5.0)
        guess = se2_compose(truth[5 + 3 * k], np.array([0.4, -0.3, 0.2]))
        args = (g.origin_xy, 0.05, h, guess, 1.0, math.radians(20), 0.5, g.p_min)
        t0 = time.perf_counter()
        a = branch_and_bound(pyr, pad, *args)
        t_b += time.perf_counter() - t0
        t0 = time.perf_counter()
        b = branch_and_bound(pyr1, pad1, *args)
        t_f += time.perf_counter() - t0
        if (a is None) != (b is None) or (a and b and abs(a.score - b.score) > 1e-6):
            raise AssertionError("branch and bound disagrees with brute force")
    return {"bnb_match_s": t_b / n_queries, "brute_force_match_s": t_f / n_queries,
            "ratio_vs_reference": t_f / t_b,
            "reference": "brute-force correlative matcher, same window (1 m, 20 deg)"}


def run(intel_max_scans: int | None = None, out_path: Path | None = None) -> dict[str, Any]:
    """Run every SLAM benchmark and write ``results/bench/slam.json``; returns the dict."""
    res: dict[str, Any] = {"area": "slam"}
    res.update(_bnb_vs_brute())
    res["pose_graphs"] = _g2o()
    path = out_path or REPO_ROOT / "results" / "bench" / "slam.json"
    if shared_data_path("intel_lab", "intel.relations").is_file():
        for every in (3, 4):  # sparser still (scans ~1.6 / 2.1 m apart): only the log as given
            for b in ("graph", "rbpf"):
                res[f"intel_x{every}_{b}"] = _intel(b, intel_max_scans, every)
        for every in (1, 2):
            cal = _intel_laser_calibration(intel_max_scans, every)
            res[f"intel_laser_calibration_every_{every}"] = cal.summary()
            for b in ("graph", "rbpf"):
                tag = f"intel_{b}" if every == 1 else f"intel_x{every}_{b}"
                res[tag] = _intel(b, intel_max_scans, every, path.parent / f"slam_{tag}.png")
                res[f"{tag}_laser_calibrated"] = _intel(b, intel_max_scans, every, None,
                                                        cal.laser_pose)
            res[f"intel_graph_every_{every}_perturbed"] = _intel_perturbed(
                intel_max_scans, every, cal.laser_pose)
    else:
        res["intel_note"] = "shared Intel data not found"
    try:
        res.update(_env3_rates())
        from eeslam.bench.slam_mc import env3_mc

        res["env3_mc"] = env3_mc()
    except ImportError as exc:  # the simulator or world package is missing
        res["env3_note"] = f"skipped: {exc}"
    atomic_write_json(path, res)
    return res


if __name__ == "__main__":
    print(json.dumps(run(), indent=2))
