"""Env-3 MC with each SLAM backend over seeds (issue #19's simulator bar: graph APE <= 0.10 m).

Each seed's MC run of the paper protocol is driven once beside the oracle mapper
(:class:`~eeslam.slam.replay.RecordingSlam`; MC steers by the known map, so its inputs do not
depend on the backend) and replayed through graph SLAM and the particle filter as configured
in ``conf/slam/`` (:func:`~eeslam.slam.replay.replay`, no end-of-run optimisation, as the
rollout). The graph figures equal the closed-loop runs of ``make tables``. Reference in the
same run: dead reckoning of the recorded odometry.
"""

from __future__ import annotations

from typing import Any

import numpy as np


def record_mc(world_name: str, seed: int, overrides: tuple[str, ...] = ()) -> Any:
    """One MC run of the paper protocol on ``env=world_name`` (plus config ``overrides``)
    beside the oracle mapper, recorded for :func:`~eeslam.slam.replay.replay`."""
    from eeslam.factory import build_env, build_policy, build_world, compose_config
    from eeslam.rollout import run_episode
    from eeslam.slam.replay import RecordingSlam

    cfg = compose_config(["+experiment=paper", "method=MC", f"env={world_name}", f"seed={seed}",
                          *overrides, "slam=oracle"])
    world = build_world(cfg.env)
    env = build_env(cfg, world=world)
    env.slam = RecordingSlam(env.slam)
    run_episode(env, build_policy(cfg, env), np.random.default_rng(seed), int(cfg.max_steps))
    return env.slam.recorded()


def _dead_reckoning(run: Any) -> np.ndarray:
    """``(T, 4)`` odometry integrated from the start pose (the first input's increment is 0)."""
    from eeslam.slam.synthetic import odometry_path

    deltas = np.array([inp.odom_delta.as_array() for inp in run.inputs])
    xyt = odometry_path(run.initial_pose.as_array(), deltas)
    return np.column_stack([[inp.t_s for inp in run.inputs], xyt])


def env3_mc(seeds: tuple[int, ...] = (0, 1, 2), world_name: str = "env3") -> dict[str, Any]:
    """APE RMSE (m, no alignment) per backend and seed, their means, CPU s per backend."""
    from eeslam.cli.slam_bench import build_backend
    from eeslam.metrics.trajectory import trajectory_error
    from eeslam.slam.replay import replay

    out: dict[str, Any] = {"world": world_name, "seeds": list(seeds),
                           "reference": "dead reckoning of the same odometry"}
    ape: dict[str, list[float]] = {"graph": [], "rbpf": [], "odometry": []}
    cpu: dict[str, float] = {"graph": 0.0, "rbpf": 0.0}
    for seed in seeds:
        run = record_mc(world_name, seed)
        truth = run.true_trajectory()
        for name in ("graph", "rbpf"):
            traj, cpu_s = replay(build_backend(name), run)
            ape[name].append(trajectory_error(truth, traj).ape_rmse_m)
            cpu[name] += cpu_s
        ape["odometry"].append(trajectory_error(truth, _dead_reckoning(run)).ape_rmse_m)
        out["scans_per_seed"] = len(run.inputs)
    for name, vals in ape.items():
        out[f"{name}_ape_rmse_m"] = vals
        out[f"{name}_ape_rmse_mean_m"] = float(np.mean(vals))
    for name, s in cpu.items():
        out[f"{name}_cpu_s"] = s
    out["graph_meets_target"] = bool(max(ape["graph"]) <= 0.10)
    return out
