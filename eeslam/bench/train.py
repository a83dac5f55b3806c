"""Benchmark of training throughput (both agents, the shared harness), in Env-2.

For each agent (``ddpg_bee``, ``d3qn_dopt``), measured in the same run on the real Env-2 envs
of its training config, with :func:`~eeslam.training.harness.train_run`:

* ``train_steps_per_s``: env steps per second **including acting, storing and updates** at the
  shipped settings (``num_envs`` batched envs, ``updates_per_env_step``, fused Adam);
* ``reference_steps_per_s``: the simple reference, CleanRL's loop: one env, one update per env
  step, the same networks and settings otherwise;
* ``train_steps_per_s_worker_collector``: the same with ``collector: worker`` (the envs
  stepped in a forked process while the learner updates);
* ``env_only_steps_per_s``: the batched envs under random actions, no learning (the ceiling);
* ``*_loop``: the same runs' rate between checkpoints (the summary's ``loop_env_steps_per_s``:
  the final checkpoint, which writes the whole prefilled replay, left out). A measurement pays
  that write and the first reset once; a long run pays a checkpoint every
  ``checkpoint_every_steps``, so the ``_loop`` figure is the one a long run sees between them.
  Each figure is over ``env_steps`` = 16,000 env steps (1,000 vector steps of 16): the fixed
  costs, ≈ 10 % of the 3,000-step calls before 2026-12-25 for D3QN, weigh 5× less, still more
  than the one checkpoint per 10⁵ steps of a training run.

Every learner starts with its replay already holding ``buffer_size`` (capped at 10^5 here)
transitions, as late in a long run: sampling from a near-empty buffer flatters it.

Each figure is the median of ``repeats`` (3) rounds of the three measurements, interleaved, so
that a host whose speed drifts within minutes moves the harness and the reference together;
every round's figures are kept in ``runs_steps_per_s``.

``speedup_vs_reference`` = ``train_steps_per_s / reference_steps_per_s``; ``meets_target``
compares with the issue's targets (DDPG ≥ 1,200, D3QN ≥ 2,000 env steps/s on this 2-core CPU),
``meets_target_loop`` the ``_loop`` figures with them.
Writes ``results/bench/train.json`` atomically and returns the dict. The machine is shared:
numbers move with the load (``load_avg_1min`` before and after is recorded).
"""

from __future__ import annotations

import os
import tempfile
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import torch

from eeslam.paths import REPO_ROOT

TARGETS = {"ddpg_bee": 1200.0, "d3qn_dopt": 2000.0}
BENCH_BUFFER = 100_000


def _setup(agent: str) -> tuple[Any, Any, dict[str, Any], dict[str, Any]]:
    from eeslam.factory import compose_config
    from eeslam.training.run import split_train_config

    ecfg, knobs, algo_node = split_train_config(compose_config([f"agent={agent}"], "train"))
    for node in (algo_node, algo_node.get("d3qn") or {}):
        if "buffer_size" in node:
            node["buffer_size"] = BENCH_BUFFER    # filled before timing (_prefill)
    return ecfg, knobs, algo_node, {"agent": agent}


def _measure(agent: str, num_envs: int | None, utd: float | None, env_steps: int,
             collector: str = "inline") -> tuple[float, float]:
    """Env steps/s of ``train_run`` over ``env_steps`` steps (updates from step 256 on): over
    the whole call, and between checkpoints (``loop_env_steps_per_s``)."""
    from hydra.utils import get_method

    from eeslam.training.harness import train_run
    from eeslam.training.run import build_envs

    ecfg, knobs, algo_node, _ = _setup(agent)
    knobs = replace(knobs, num_envs=num_envs or knobs.num_envs,
                    updates_per_env_step=knobs.updates_per_env_step if utd is None else utd,
                    total_env_steps=env_steps, learning_starts=256,
                    checkpoint_every_steps=10**9, eval_every_steps=0, progress=False,
                    resume=False, validation=[], collector=collector)
    envs = build_envs(ecfg, knobs)
    if collector == "worker":
        from eeslam.training.collector import WorkerEnvs

        envs = WorkerEnvs(envs)
    algo = get_method(str(ecfg.agent.algorithm))(algo_node, knobs=knobs, envs=envs, seed=0,
                                                 device=torch.device("cpu"))
    _prefill(algo, envs, BENCH_BUFFER)
    with tempfile.TemporaryDirectory() as tmp:
        s = train_run(envs, algo, knobs, Path(tmp), seed=0)
    envs.close()
    return float(s["env_steps_per_s"]), float(s["loop_env_steps_per_s"])


def _prefill(algo: Any, envs: Any, n: int) -> None:
    """Fill the replay with ``n`` stored transitions first, so that sampling and priority
    updates cost what they cost late in a long run (a near-empty buffer flatters them)."""
    space = envs.single_observation_space
    space.seed(0)
    rng = np.random.default_rng(0)
    b = int(envs.num_envs)
    obs = {k: np.stack([space[k].sample() for _ in range(b)]) for k in space.spaces}
    zeros = np.zeros(b, dtype=bool)
    for _ in range(n // b):
        acts = algo.warmup_act(b)
        algo.observe(obs, obs, acts, rng.standard_normal(b).astype(np.float32), zeros, zeros)


def _env_only(agent: str, seconds: float) -> float:
    from eeslam.training.run import build_envs

    ecfg, knobs, _, _ = _setup(agent)
    envs = build_envs(ecfg, knobs)
    envs.reset(seed=0)
    rng = np.random.default_rng(0)
    steps, t = 0, time.perf_counter()
    while time.perf_counter() - t < seconds:
        a = np.stack([rng.uniform(0, 1, knobs.num_envs), rng.uniform(-1, 1, knobs.num_envs)], 1)
        envs.step(a.astype(np.float32))
        steps += knobs.num_envs
    return steps / (time.perf_counter() - t)


def run(out: Path | None = None, env_steps: int = 16_000, reference_env_steps: int = 800,
        env_seconds: float = 3.0, repeats: int = 3) -> dict[str, Any]:
    """Measure both agents and write ``results/bench/train.json``; returns the dict."""
    torch.set_num_threads(1)
    load0 = os.getloadavg()[0]
    result: dict[str, Any] = {"area": "train", "torch_threads": 1, "cpu_count": os.cpu_count(),
                              "env": "env2", "repeats": int(repeats)}
    for agent in ("ddpg_bee", "d3qn_dopt"):
        _, knobs, _, _ = _setup(agent)
        runs: dict[str, list[float]] = {k: [] for k in ("inline", "inline_loop", "worker",
                                                        "worker_loop", "reference")}
        for _ in range(max(int(repeats), 1)):   # interleaved: each repeat sees the same host
            for key, collector in (("inline", "inline"), ("worker", "worker")):
                rate, loop = _measure(agent, None, None, env_steps, collector)
                runs[key].append(round(rate, 1))
                runs[f"{key}_loop"].append(round(loop, 1))
            runs["reference"].append(round(_measure(agent, 1, 1.0, reference_env_steps)[0], 1))
        ours, ours_loop, worker, worker_loop, ref = (
            float(np.median(runs[k])) for k in ("inline", "inline_loop", "worker", "worker_loop",
                                                "reference"))
        result[agent] = {
            "num_envs": knobs.num_envs, "updates_per_env_step": knobs.updates_per_env_step,
            "shipped_collector": knobs.collector,
            "train_steps_per_s": round(ours, 1),
            "train_steps_per_s_worker_collector": round(worker, 1),
            "train_steps_per_s_loop": round(ours_loop, 1),
            "train_steps_per_s_worker_collector_loop": round(worker_loop, 1),
            "reference_steps_per_s": round(ref, 1),
            "env_only_steps_per_s": round(_env_only(agent, env_seconds), 1),
            "speedup_vs_reference": round(ours / ref, 3),
            "speedup_worker_vs_reference": round(worker / ref, 3),
            "target_steps_per_s": TARGETS[agent],
            "meets_target": max(ours, worker) >= TARGETS[agent],
            "meets_target_loop": max(ours_loop, worker_loop) >= TARGETS[agent],
            "hours_for_6e6_steps": round(6e6 / max(ours, worker) / 3600, 2),
            "runs_steps_per_s": runs,
        }
    result["reference"] = ("CleanRL's loop: one env, one gradient update per env step, same "
                           "networks, settings and harness")
    result["load_avg_1min"] = [round(load0, 2), round(os.getloadavg()[0], 2)]
    from eeslam.atomic import atomic_write_json

    path = out if out is not None else REPO_ROOT / "results" / "bench" / "train.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_json(path, result)
    return result
