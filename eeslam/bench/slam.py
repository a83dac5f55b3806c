"""SLAM benchmark: Intel figures of both backends, GTSAM solves of standard pose graphs,
per-scan update rates in simulated Env-3, and branch and bound vs brute-force matching.

``run() -> dict`` writes ``results/bench/slam.json`` atomically. ``ratio_vs_reference`` is the
speed-up of branch-and-bound loop-closure matching over the brute-force correlative matcher
(``levels = 1``) on the same queries, measured in the same run (equal scores are asserted).
"""

from __future__ import annotations

import json
import logging
import math
import time
from pathlib import Path
from typing import Any

import numpy as np

from eeslam.atomic import atomic_write_json
from eeslam.paths import REPO_ROOT, shared_data_path

log = logging.getLogger(__name__)


def _intel(backend: str, max_scans: int | None) -> dict[str, Any]:
    from eeslam.cli.slam_bench import build_backend
    from eeslam.datasets.carmen import read_laser_log
    from eeslam.datasets.relations import read_relations
    from eeslam.slam.log_runner import ape_vs_reference, run_on_log, score_relations, spec_for_log

    d = shared_data_path("intel_lab")
    lg = read_laser_log(d / "intel_scans_odom_abs_ts.json")
    ref = read_laser_log(d / "intel_scans_corrected_abs_ts.json")
    rel_path = d / "intel.relations"
    slam = build_backend(backend)
    cpu0 = time.process_time()
    run = run_on_log(slam, lg, spec_for_log(lg, 0.05, 35.0), max_scans=max_scans)
    cpu_s = time.process_time() - cpu0  # wall time is noisy on a shared machine
    out = score_relations(run, read_relations(rel_path), str(rel_path), 0.01)
    out["cpu_s"] = cpu_s
    for k in ("n_loop_closures", "n_loop_searches", "n_global_searches", "n_global_closures"):
        if hasattr(slam, k):
            out[k] = int(getattr(slam, k))
    out.update(ape_vs_reference(run, np.array([r.t_s for r in ref.records]), ref.odom_array()))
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
    from eeslam.cli.slam_bench import build_backend
    from eeslam.slam.base import SlamInput

    world, steps = _env3_inputs(n_steps, seed)
    out: dict[str, Any] = {"env3_steps": len(steps)}
    for name in ("graph", "rbpf"):
        slam = build_backend(name)
        slam.reset(world.spec, steps[0].pose_odom, np.random.default_rng(seed))
        t0 = time.perf_counter()
        for s in steps:
            slam.update(SlamInput(s.odom_delta, s.scan, s.t_s))
        wall = time.perf_counter() - t0
        est = slam.trajectory()[:, 1:3]
        true = np.array([s.pose_true.as_array()[:2] for s in steps])
        out[f"{name}_scans_per_s"] = len(steps) / wall
        out[f"{name}_env3_final_error_m"] = float(np.hypot(*(est[-1] - true[-1])))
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
    if shared_data_path("intel_lab", "intel.relations").is_file():
        for b in ("graph", "rbpf"):
            res[f"intel_{b}"] = _intel(b, intel_max_scans)
    else:
        res["intel_note"] = "shared Intel data not found"
    try:
        res.update(_env3_rates())
    except ImportError as exc:  # the simulator or world package is missing
        res["env3_note"] = f"skipped: {exc}"
    path = out_path or REPO_ROOT / "results" / "bench" / "slam.json"
    atomic_write_json(path, res)
    return res


if __name__ == "__main__":
    print(json.dumps(run(), indent=2))
