"""The DDPG training loop (Zhao & Hwang 2024, §3.1 and §4.1.2), CleanRL-style.

One obvious loop over batched environments (Gymnasium autoreset mode SAME_STEP): act with
``μ(s) + OU noise`` (uniform random actions for the first ``learning_starts`` env steps), store
``(s, a, r, s', terminated)`` with ``s'`` = ``info["final_obs"]`` for finished episodes, then
``updates_per_step`` gradient updates per vector step. Episodes end on collision (terminated) or
at the step limit (truncated, bootstrapped). Every ``checkpoint_every_steps`` the full state is
written to ``resume.pt`` (and the actor to ``policy.pt``); a run started again in the same folder
continues from there and produces the same curve as an uninterrupted run with the same seed.

Logs: ``train_log.csv`` (one row per episode, with the collision rate over the last
``collision_window`` episodes and the paper's cumulative ``N_c / T_E``), TensorBoard under
``tb/`` (``charts/``, ``losses/``), a tqdm progress bar.
"""

from __future__ import annotations

import contextlib
import csv
import logging
import math
import pickle
import time
from collections import deque
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch
from tqdm import tqdm

from eeslam.agents.checkpoint import load_resume, save_policy, save_resume
from eeslam.agents.ddpg import ACTION_HIGH, ACTION_LOW, Ddpg, DdpgConfig
from eeslam.agents.networks import preprocess_obs
from eeslam.agents.noise import OUNoise
from eeslam.agents.replay import ReplayBuffer
from eeslam.errors import EeslamInputError

log = logging.getLogger(__name__)

LOG_FIELDS = (
    "episode", "global_step", "env", "return", "length", "termination", "collided",
    "completeness", "collision_rate_window", "collision_rate_cum", "wall_s",
)


@dataclass(frozen=True)
class TrainConfig:
    """Settings of one training run (``train:`` node of ``conf/agent/ddpg_bee.yaml``)."""

    total_env_steps: int = 6_000_000
    """stop after this many environment steps (Table 2: T = 6·10⁶)"""
    wall_time_s: float | None = None
    """stop (and checkpoint) after this much wall time in this call; None: no time box"""
    num_envs: int = 4
    """environments stepped together"""
    updates_per_step: int = 1
    """gradient updates per vector step (update-to-data ratio updates_per_step / num_envs)"""
    learning_starts: int = 2000
    """env steps of uniform random actions before learning starts"""
    buffer_size: int = 100_000
    """replay capacity (transitions; the paper does not give it)"""
    checkpoint_every_steps: int = 20_000
    """env steps between resume checkpoints"""
    collision_window: int = 100
    """episodes in the moving collision-rate window"""
    noise_sigma: float = 0.15
    """OU σ (Table 2)"""
    noise_theta: float = 0.15
    """OU θ (Lillicrap et al.)"""
    noise_dt: float = 1.0
    """OU time step in control steps"""
    log_every_updates: int = 200
    """TensorBoard loss logging period"""
    progress: bool = True
    """show a tqdm progress bar"""
    seed: int = 0
    """seeds networks, environments, noise, replay sampling and warm-up actions"""


def _rngs(seed: int) -> dict[str, np.random.Generator]:
    ss = np.random.SeedSequence(seed)
    return dict(zip(("action", "noise", "replay"), (np.random.default_rng(s) for s in ss.spawn(3))))


def _row_of(container: Any, i: int) -> Any:
    """Element ``i`` of a batched info value (array, list or dict-of-arrays)."""
    if isinstance(container, dict):
        return {k: _row_of(v, i) for k, v in container.items() if not str(k).startswith("_")}
    return container[i]


def final_observation(infos: dict[str, Any], i: int) -> dict[str, np.ndarray]:
    """The terminal observation of environment ``i`` from a SAME_STEP vector ``info``."""
    fo = infos["final_obs"]
    row = _row_of(fo, i)
    if row is None:
        raise KeyError(f"info['final_obs'] has no entry for environment {i}")
    return {k: np.asarray(v) for k, v in row.items()}


def episode_end(infos: dict[str, Any], i: int, terminated: bool) -> tuple[str, bool, float]:
    """``(termination, collided, completeness)`` of the episode that environment ``i`` just ended
    (read from ``final_info`` when the vector env provides it, else from ``info``)."""
    src: Any = infos.get("final_info")
    if src is None or (isinstance(src, dict) and not src):
        src = infos
    row = _row_of(src, i) if not isinstance(src, dict) else {
        k: _row_of(v, i) for k, v in src.items() if not str(k).startswith("_")}
    term = row.get("termination") if isinstance(row, dict) else None
    if not term:
        term = "collision" if terminated else "step_limit"
    collided = bool(row.get("collided", term == "collision")) if isinstance(row, dict) else (
        term == "collision")
    comp = row.get("completeness", math.nan) if isinstance(row, dict) else math.nan
    return str(term), collided, float(comp)


class _Logs:
    """CSV + TensorBoard writers for one run folder."""

    def __init__(self, out_dir: Path, rows: list[dict[str, Any]], purge_step: int | None) -> None:
        self.csv_path = out_dir / "train_log.csv"
        with self.csv_path.open("w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=LOG_FIELDS)
            w.writeheader()
            w.writerows(rows)
        from torch.utils.tensorboard import SummaryWriter

        self.tb = SummaryWriter(str(out_dir / "tb"), purge_step=purge_step)

    def episode(self, row: dict[str, Any]) -> None:
        with self.csv_path.open("a", newline="") as f:
            csv.DictWriter(f, fieldnames=LOG_FIELDS).writerow(row)
        step = int(row["global_step"])
        self.tb.add_scalar("charts/episodic_return", float(row["return"]), step)
        self.tb.add_scalar("charts/episodic_length", int(row["length"]), step)
        self.tb.add_scalar("charts/collision_rate_window", float(row["collision_rate_window"]),
                           step)
        self.tb.add_scalar("charts/completeness", float(row["completeness"]), step)

    def close(self) -> None:
        self.tb.close()


def _save(out_dir: Path, agent: Ddpg, st: dict[str, Any], envs: Any) -> None:
    try:
        env_blob: bytes | None = pickle.dumps(envs)
    except (pickle.PicklingError, TypeError, AttributeError) as exc:
        log.warning("environments cannot be pickled (%s): a resume restarts their episodes", exc)
        env_blob = None
    save_resume(out_dir / "resume.pt", {**st, "agent": agent.state_dict(), "envs": env_blob})
    save_policy(out_dir / "policy.pt", agent.actor, agent.cfg, {
        "global_step": int(st["global_step"]), "episodes": len(st["rows"]),
        "seed": int(st["seed"]),
    })


def _restore(path: Path, agent: Ddpg, rb: ReplayBuffer, rngs: dict[str, np.random.Generator],
             noise: OUNoise, envs: Any, seed: int) -> tuple[Any, Any, dict[str, Any]]:
    """Load ``resume.pt`` into the agent, replay, RNGs and noise; returns the (unpickled)
    environments, their current observation and the loop state."""
    saved = load_resume(path)
    try:
        agent.load_state_dict(saved["agent"])
        rb.load_state_dict(saved["replay"])
    except (KeyError, RuntimeError, ValueError) as exc:
        raise EeslamInputError(path, "agent", "does not fit this run's networks or replay (written "
                               f"with other settings or an older eeslam?): {exc}") from exc
    for name, g in rngs.items():
        g.bit_generator.state = saved["rng"][name]
    noise.state[:] = saved["noise"]
    if saved.get("envs") is not None:
        envs.close()
        envs = pickle.loads(saved["envs"])
        obs = saved["obs"]
    else:
        obs, _ = envs.reset(seed=seed + int(saved["global_step"]))
        saved["ep_return"][:] = 0.0
        saved["ep_len"][:] = 0
    st = {key: saved[key] for key in ("global_step", "rows", "ep_return", "ep_len", "seed",
                                      "elapsed_s")}
    log.info("resumed %s at env step %d", path, st["global_step"])
    return envs, obs, st


def subnormals_flushed() -> bool:
    """``True`` when this thread's CPU flushes subnormal floats to zero (FTZ/DAZ set)."""
    tiny = np.array([np.finfo(np.float32).smallest_subnormal], dtype=np.float32)
    return bool((tiny * np.float32(1.0))[0] == 0.0)


@contextlib.contextmanager
def flushing_subnormals() -> Iterator[None]:
    """Flush subnormal floats to zero inside the block, then restore the caller's setting.

    Adam's second moments of near-dead units underflow to subnormal floats, which the CPU
    computes ~10x slower (measured: fused Adam 1.8 -> 0.6 ms per step in a real run); flushing
    them is deterministic. The flag is process state that other code (hypothesis, numerics
    tests) relies on, so it is put back on exit.
    """
    before = subnormals_flushed()
    torch.set_flush_denormal(True)
    try:
        yield
    finally:
        torch.set_flush_denormal(before)


def train_loop(
    envs: Any,
    cfg: DdpgConfig,
    tcfg: TrainConfig,
    out_dir: Path,
    resume: bool = True,
    stop_at_step: int | None = None,
) -> dict[str, Any]:
    """Train DDPG on ``envs`` (a SAME_STEP vector env with the Eq. 20 dict observation).

    Parameters
    ----------
    envs
        ``num_envs`` must equal ``tcfg.num_envs``; ``step`` returns ``(obs, reward, terminated,
        truncated, info)`` batched, with ``info["final_obs"]`` for finished episodes.
    cfg, tcfg
        DDPG hyperparameters and run settings.
    out_dir
        Run folder (``resume.pt``, ``policy.pt``, ``train_log.csv``, ``tb/``).
    resume
        Continue from ``out_dir/resume.pt`` when it exists.
    stop_at_step
        Stop (with a checkpoint) once this many env steps are done (simulates an interruption).

    Returns
    -------
    dict
        ``global_step``, ``episodes``, ``updates``, ``wall_s``, ``env_steps_per_s``,
        ``collision_rate_window`` (last), ``collision_rate_cum``, ``finished`` (reached
        ``total_env_steps``), paths.
    """
    with flushing_subnormals():
        return _train_loop(envs, cfg, tcfg, out_dir, resume, stop_at_step)


def _train_loop(envs: Any, cfg: DdpgConfig, tcfg: TrainConfig, out_dir: Path, resume: bool,
                stop_at_step: int | None) -> dict[str, Any]:
    torch.set_num_threads(1)
    out_dir.mkdir(parents=True, exist_ok=True)
    n_env = int(envs.num_envs)
    if n_env != tcfg.num_envs:
        raise ValueError(f"envs.num_envs={n_env} != train.num_envs={tcfg.num_envs}")
    agent = Ddpg(cfg, seed=tcfg.seed)
    rngs = _rngs(tcfg.seed)
    k = cfg.net.pooled_cells
    rb = ReplayBuffer(tcfg.buffer_size, {"scan": (cfg.net.n_scan,), "prev_action": (2,),
                                         "map": (1, k, k)})
    noise = OUNoise((n_env, 2), rngs["noise"], tcfg.noise_sigma, tcfg.noise_theta, dt=tcfg.noise_dt)
    resume_path = out_dir / "resume.pt"
    if resume and resume_path.exists():
        envs, obs, st = _restore(resume_path, agent, rb, rngs, noise, envs, tcfg.seed)
        purge: int | None = int(st["global_step"])
    else:
        obs, _ = envs.reset(seed=tcfg.seed)
        st = {"global_step": 0, "rows": [], "ep_return": np.zeros(n_env), "seed": tcfg.seed,
              "ep_len": np.zeros(n_env, dtype=np.int64), "elapsed_s": 0.0}
        purge = None
    logs = _Logs(out_dir, st["rows"], purge)
    collided_hist: deque[bool] = deque((bool(r["collided"]) for r in st["rows"]),
                                       maxlen=tcfg.collision_window)
    n_coll = sum(bool(r["collided"]) for r in st["rows"])
    pobs = preprocess_obs(obs, cfg.net.map_pool)
    lo, hi = np.array(ACTION_LOW, np.float32), np.array(ACTION_HIGH, np.float32)
    t0, step0 = time.perf_counter(), int(st["global_step"])
    end_step = tcfg.total_env_steps if stop_at_step is None else min(stop_at_step,
                                                                     tcfg.total_env_steps)
    next_ckpt = (st["global_step"] // tcfg.checkpoint_every_steps + 1) * tcfg.checkpoint_every_steps
    bar = tqdm(total=end_step, initial=st["global_step"], disable=not tcfg.progress,
               unit="step", dynamic_ncols=True)
    losses: dict[str, float] = {}
    while st["global_step"] < end_step:
        if tcfg.wall_time_s is not None and time.perf_counter() - t0 >= tcfg.wall_time_s:
            log.info("time box of %.0f s reached at env step %d", tcfg.wall_time_s,
                     st["global_step"])
            break
        if st["global_step"] < tcfg.learning_starts:
            actions = rngs["action"].uniform(lo, hi, size=(n_env, 2)).astype(np.float32)
        else:
            actions = np.clip(agent.act(pobs) + noise.sample(), lo, hi)
        next_obs, rewards, term, trunc, infos = envs.step(actions)
        term, trunc = np.asarray(term, bool), np.asarray(trunc, bool)
        done = term | trunc
        pnext = preprocess_obs(next_obs, cfg.net.map_pool)
        real_next = {key: v.copy() for key, v in pnext.items()}
        for i in np.flatnonzero(done):
            fin = preprocess_obs(final_observation(infos, int(i)), cfg.net.map_pool)
            for key in real_next:
                real_next[key][i] = fin[key][0]
        rb.add(pobs, real_next, actions, np.asarray(rewards, np.float32), term)
        st["ep_return"] += np.asarray(rewards, np.float64)
        st["ep_len"] += 1
        st["global_step"] += n_env
        for i in np.flatnonzero(done):
            termination, collided, comp = episode_end(infos, int(i), bool(term[i]))
            collided_hist.append(collided)
            n_coll += int(collided)
            row = {
                "episode": len(st["rows"]), "global_step": st["global_step"], "env": int(i),
                "return": round(float(st["ep_return"][i]), 6), "length": int(st["ep_len"][i]),
                "termination": termination, "collided": int(collided),
                "completeness": round(comp, 6),
                "collision_rate_window": round(sum(collided_hist) / len(collided_hist), 6),
                "collision_rate_cum": round(n_coll / (len(st["rows"]) + 1), 6),
                "wall_s": round(st["elapsed_s"] + time.perf_counter() - t0, 3),
            }
            st["rows"].append(row)
            logs.episode(row)
        noise.reset(done)
        st["ep_return"][done] = 0.0
        st["ep_len"][done] = 0
        pobs = pnext
        if st["global_step"] >= tcfg.learning_starts and len(rb) >= cfg.batch_size:
            for _ in range(tcfg.updates_per_step):
                losses = agent.update(rb.sample(cfg.batch_size, rngs["replay"]))
                if agent.n_updates % tcfg.log_every_updates == 0:
                    for key, val in losses.items():
                        logs.tb.add_scalar(key, val, st["global_step"])
        bar.update(n_env)
        if st["global_step"] >= next_ckpt:
            next_ckpt += tcfg.checkpoint_every_steps
            _checkpoint(out_dir, agent, st, rb, rngs, noise, envs, pnext_raw=next_obs,
                        elapsed=time.perf_counter() - t0)
    bar.close()
    wall = time.perf_counter() - t0      # the loop itself (the final checkpoint is not timed)
    _checkpoint(out_dir, agent, st, rb, rngs, noise, envs, pnext_raw=next_obs if
                st["global_step"] > step0 else obs, elapsed=wall)
    logs.tb.add_scalar("charts/SPS", (st["global_step"] - step0) / max(wall, 1e-9),
                       st["global_step"])
    logs.close()
    envs.close()
    rows = st["rows"]
    return {
        "global_step": int(st["global_step"]), "episodes": len(rows),
        "updates": agent.n_updates, "wall_s": wall,
        "env_steps_per_s": (st["global_step"] - step0) / max(wall, 1e-9),
        "collision_rate_window": float(rows[-1]["collision_rate_window"]) if rows else math.nan,
        "collision_rate_cum": float(rows[-1]["collision_rate_cum"]) if rows else math.nan,
        "finished": bool(st["global_step"] >= tcfg.total_env_steps),
        "out_dir": str(out_dir), "policy": str(out_dir / "policy.pt"),
        "log_csv": str(out_dir / "train_log.csv"), "last_losses": losses,
    }


def _checkpoint(out_dir: Path, agent: Ddpg, st: dict[str, Any], rb: ReplayBuffer,
                rngs: dict[str, np.random.Generator], noise: OUNoise, envs: Any,
                pnext_raw: dict[str, np.ndarray], elapsed: float) -> None:
    state = {
        **st, "elapsed_s": float(st["elapsed_s"]) + elapsed,
        "replay": rb.state_dict(),
        "rng": {name: g.bit_generator.state for name, g in rngs.items()},
        "noise": noise.state.copy(), "obs": {k: np.asarray(v).copy() for k, v in pnext_raw.items()},
    }
    _save(out_dir, agent, state, envs)
