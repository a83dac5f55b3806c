"""Benchmark of DDPG training throughput on this CPU (one thread), in Env-2.

Measured in the same run:

* ``env_steps_per_s``: :class:`~eeslam.env.vector.BatchActiveSlamEnv` (``num_envs`` copies,
  oracle mapping, BEE reward) under uniform random actions;
* ``updates_per_s``: :meth:`~eeslam.agents.ddpg.Ddpg.update` with the shipped DDPG settings
  (batch 64, fused Adam, the critic's state features shared by the critic and actor steps);
* ``reference_updates_per_s``: the textbook update on the same networks, settings and batch
  (default Adam, full forward passes, the actor loss back-propagated through the whole critic),
  CleanRL's loop;
* ``train_steps_per_s``: env steps per second of :func:`~eeslam.agents.loop.train_loop`
  including acting, replay and one update per vector step of ``num_envs`` (target ≥ 300);
  ``train_steps_per_s_shipped``: the same with the shipped config's ``updates_per_step``.

``ratio_vs_reference`` = ``updates_per_s / reference_updates_per_s`` (above 1 = faster).
Writes ``results/bench/train.json`` atomically and returns the dict. The machine is shared:
numbers move with the load (``load_avg_1min`` is recorded).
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
import torch.nn.functional as F

from eeslam.agents.ddpg import (
    ACTION_HIGH,
    ACTION_LOW,
    Ddpg,
    DdpgConfig,
    config_from_dict,
    td_target,
)
from eeslam.agents.loop import TrainConfig, flushing_subnormals, train_loop
from eeslam.agents.replay import ReplayBuffer
from eeslam.paths import CONF_DIR, REPO_ROOT


def _envs(num_envs: int, max_episode_steps: int = 1000) -> Any:
    from hydra import compose, initialize_config_dir

    from eeslam.agents.train import build_train_envs

    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        cfg = compose("train")
    return build_train_envs(cfg, num_envs, max_episode_steps, None,
                            cfg.agent.train.get("random_start_clearance_m"))


def _shipped() -> tuple[DdpgConfig, int]:
    """The shipped training config's DDPG settings and ``updates_per_step``."""
    from omegaconf import OmegaConf

    cfg = OmegaConf.load(CONF_DIR / "agent" / "ddpg_bee.yaml")
    ddpg = OmegaConf.to_container(cfg.train.ddpg, resolve=True)
    assert isinstance(ddpg, dict)
    return config_from_dict(ddpg), int(cfg.train.updates_per_step)


def _filled_buffer(cfg: DdpgConfig, rng: np.random.Generator, n: int = 2048) -> ReplayBuffer:
    k = cfg.net.pooled_cells
    rb = ReplayBuffer(n, {"scan": (cfg.net.n_scan,), "prev_action": (2,), "map": (1, k, k)})
    obs = {"scan": rng.random((n, cfg.net.n_scan)), "prev_action": rng.random((n, 2)),
           "map": rng.integers(0, 3, (n, 1, k, k)) / 2.0}
    rb.add(obs, obs, rng.uniform(-1, 1, (n, 2)), rng.standard_normal(n), rng.random(n) < 0.01)
    return rb


def _reference_update(agent: Ddpg, batch: dict) -> None:
    """The textbook update (CleanRL's ddpg/td3_continuous_action): the same target, then full
    forward passes for the critic loss and the actor loss (through the whole critic), default
    Adam, a per-parameter soft update."""
    cfg, critic = agent.cfg, agent.critic
    y = td_target(batch["rewards"], batch["terminated"], agent.target_q(batch["next_obs"]),
                  cfg.gamma)  # the target is full forward passes in both
    qs = critic.all_q(critic.encoder(batch["obs"]), batch["actions"])
    loss = sum(F.mse_loss(q, y) for q in qs)
    agent.critic_opt.zero_grad()
    loss.backward()  # type: ignore[union-attr]
    agent.critic_opt.step()
    agent.n_updates += 1
    if agent.n_updates % cfg.policy_delay:
        return
    actor_loss = -critic(batch["obs"], agent.actor(batch["obs"])).mean()
    agent.actor_opt.zero_grad()
    actor_loss.backward()
    agent.actor_opt.step()
    for tgt, src in ((agent.critic_target, critic), (agent.actor_target, agent.actor)):
        for tp, p in zip(tgt.parameters(), src.parameters()):
            tp.data.copy_(cfg.tau * p.data + (1 - cfg.tau) * tp.data)


def _rate(fn: Any, n: int) -> float:
    for _ in range(5):
        fn()
    t = time.perf_counter()
    for _ in range(n):
        fn()
    return n / (time.perf_counter() - t)


def run(out: Path | None = None, num_envs: int = 4, n_updates: int = 150,
        env_seconds: float = 3.0, train_env_steps: int = 1200) -> dict[str, Any]:
    """Measure and write ``results/bench/train.json``; returns the dict."""
    with flushing_subnormals():    # as train_loop does
        return _run(out, num_envs, n_updates, env_seconds, train_env_steps)


def _run(out: Path | None, num_envs: int, n_updates: int, env_seconds: float,
         train_env_steps: int) -> dict[str, Any]:
    torch.set_num_threads(1)
    rng = np.random.default_rng(0)
    cfg, shipped = _shipped()
    rb = _filled_buffer(cfg, rng)
    ours = Ddpg(cfg, seed=0)
    ref = Ddpg(replace(cfg, fused_adam=False), seed=0)
    ups = _rate(lambda: ours.update(rb.sample(cfg.batch_size, rng)), n_updates)
    ref_ups = _rate(lambda: _reference_update(ref, rb.sample(cfg.batch_size, rng)), n_updates)

    envs = _envs(num_envs)
    envs.reset(seed=0)
    lo, hi = np.array(ACTION_LOW), np.array(ACTION_HIGH)
    steps, t = 0, time.perf_counter()
    while time.perf_counter() - t < env_seconds:
        envs.step(rng.uniform(lo, hi, (num_envs, 2)).astype(np.float32))
        steps += num_envs
    env_sps = steps / (time.perf_counter() - t)
    envs.close()

    loop_sps: dict[int, float] = {}
    loop_updates = 0
    for ups_per_step in sorted({1, shipped}):
        tcfg = TrainConfig(total_env_steps=train_env_steps, num_envs=num_envs,
                           updates_per_step=ups_per_step, learning_starts=cfg.batch_size * 2,
                           buffer_size=10_000, checkpoint_every_steps=10**9, progress=False,
                           seed=0)
        with tempfile.TemporaryDirectory() as tmp:
            summary = train_loop(_envs(num_envs), cfg, tcfg, Path(tmp), resume=False)
        loop_sps[ups_per_step] = round(float(summary["env_steps_per_s"]), 1)
        loop_updates = max(loop_updates, int(summary["updates"]))
    result = {
        "area": "train",
        "num_envs": num_envs, "updates_per_step": 1, "batch_size": cfg.batch_size,
        "twin_critic": cfg.twin_critic, "policy_delay": cfg.policy_delay,
        "torch_threads": torch.get_num_threads(),
        "env_steps_per_s": round(env_sps, 1),
        "updates_per_s": round(ups, 1),
        "reference_updates_per_s": round(ref_ups, 1),
        "train_steps_per_s": loop_sps[1],
        "shipped_updates_per_step": shipped,
        "train_steps_per_s_shipped": loop_sps[shipped],
        "train_updates": loop_updates,
        "target_train_steps_per_s": 300,
        "ratio_vs_reference": round(ups / ref_ups, 3),
        "reference": "same networks and settings, CleanRL's textbook update (full forward passes, "
                     "default Adam, actor loss through the full critic, per-parameter soft update)",
        "load_avg_1min": round(os.getloadavg()[0], 2),
    }
    from eeslam.atomic import atomic_write_json

    path = out if out is not None else REPO_ROOT / "results" / "bench" / "train.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_json(path, result)
    return result
