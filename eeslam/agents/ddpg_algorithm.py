"""The paper's DDPG (+ TD3 options) as an :class:`~eeslam.training.algorithm.Algorithm`.

Acting: ``μ(s) + OU noise`` (Table 2's σ; one noise process per env, reset when its episode
ends), uniform random actions before ``learning_starts``. Storing: the preprocessed Eq. 20
observation (map crop pooled ``map_pool``×) in a FIFO replay. Update: :meth:`Ddpg.update`.
``build(node, knobs, envs, seed, device)`` is ``agent.algorithm`` of ``ddpg_bee``; the node is
``agent.train`` less the shared knobs: ``ddpg`` (:class:`DdpgConfig`), ``preset`` (``null`` or
``table2``, written over ``ddpg``), ``buffer_size`` and ``noise`` (``sigma``, ``theta``, ``dt``).
The evaluation file is :func:`~eeslam.agents.checkpoint.save_policy`'s, unchanged: the shipped
``eeslam/checkpoints/ddpg_bee/policy.pt`` loads as before.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import torch

from eeslam.agents.checkpoint import save_policy
from eeslam.agents.ddpg import (
    ACTION_HIGH,
    ACTION_LOW,
    TABLE2,
    Ddpg,
    DdpgConfig,
    config_from_dict,
    config_to_dict,
)
from eeslam.agents.networks import NetConfig, preprocess_obs
from eeslam.agents.noise import OUNoise
from eeslam.agents.replay import ReplayBuffer
from eeslam.errors import EeslamInputError
from eeslam.training.knobs import TrainKnobs

#: ``preset`` values: ``null`` (the ``ddpg`` node as written) or ``table2``.
PRESETS = {"table2": TABLE2}
ALGO_KEYS = ("ddpg", "preset", "buffer_size", "noise")


def ddpg_config_of(node: dict[str, Any]) -> DdpgConfig:
    """The DDPG hyperparameters of the algorithm node (``preset`` applied)."""
    extra = sorted(set(node) - set(ALGO_KEYS))
    if extra:
        raise EeslamInputError(None, f"agent.train.{extra[0]}", "unknown training option")
    ddpg = dict(node.get("ddpg") or {})
    preset = node.get("preset")
    if preset:
        if preset not in PRESETS:
            raise EeslamInputError(None, "agent.train.preset",
                                   f"unknown preset {preset!r}; known: {sorted(PRESETS)}")
        ddpg.update(PRESETS[str(preset)])
    try:
        return config_from_dict(ddpg)
    except (TypeError, ValueError) as exc:
        raise EeslamInputError(None, "agent.train.ddpg", str(exc)) from exc


def table2_deviations(dcfg: DdpgConfig) -> dict[str, dict[str, float]]:
    """The DDPG values of ``dcfg`` that differ from Table 2: ``{key: {"used", "table2"}}``."""
    used = {k: float(getattr(dcfg, k)) for k in TABLE2}
    return {k: {"used": used[k], "table2": float(v)} for k, v in TABLE2.items()
            if used[k] != float(v)}


class DdpgAlgorithm:
    """DDPG acting, storing and updating for ``n_env`` environments."""

    name = "ddpg"

    def __init__(self, cfg: DdpgConfig, n_env: int, seed: int, buffer_size: int = 100_000,
                 noise_sigma: float = 0.15, noise_theta: float = 0.15,
                 noise_dt: float = 1.0) -> None:
        self.cfg = cfg
        self.agent = Ddpg(cfg, seed=seed)
        ss = np.random.SeedSequence(seed)
        self.rngs = dict(zip(("action", "noise", "replay"),
                             (np.random.default_rng(s) for s in ss.spawn(3)), strict=True))
        self.rb = ReplayBuffer(buffer_size, cfg.net.obs_shapes())
        self.noise = OUNoise((n_env, 2), self.rngs["noise"], noise_sigma, noise_theta,
                             dt=noise_dt)
        self.lo, self.hi = np.array(ACTION_LOW, np.float32), np.array(ACTION_HIGH, np.float32)
        self._cache: tuple[dict[str, np.ndarray], dict[str, np.ndarray]] | None = None

    @property
    def n_updates(self) -> int:
        return self.agent.n_updates

    def _pre(self, obs: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        """``preprocess_obs(obs)``, computed once per batch: act() then observe() read the same
        ``obs``, and observe()'s ``next_obs`` is the next act()'s ``obs`` (the harness passes the
        very object on; a batch with finished episodes is another object and is recomputed)."""
        if self._cache is not None and self._cache[0] is obs:
            return self._cache[1]
        p = preprocess_obs(obs, self.cfg.net)
        self._cache = (obs, p)
        return p

    def act(self, obs: dict[str, np.ndarray], explore: bool, global_step: int) -> np.ndarray:
        del global_step
        a = self.agent.act(self._pre(obs))
        return np.clip(a + self.noise.sample(), self.lo, self.hi) if explore else a

    def warmup_act(self, n: int) -> np.ndarray:
        return self.rngs["action"].uniform(self.lo, self.hi, size=(n, 2)).astype(np.float32)

    def observe(self, obs: dict[str, np.ndarray], next_obs: dict[str, np.ndarray],
                actions: np.ndarray, rewards: np.ndarray, terminated: np.ndarray,
                done: np.ndarray) -> None:
        pnext = preprocess_obs(next_obs, self.cfg.net)
        self.rb.add(self._pre(obs), pnext, actions, rewards, terminated)
        self._cache = (next_obs, pnext)  # the next act() sees this batch (when no episode ended)
        self.noise.reset(done)

    def update(self, global_step: int) -> dict[str, float]:
        del global_step
        return self.agent.update(self.rb.sample(self.cfg.batch_size, self.rngs["replay"]))

    def state_dict(self) -> dict[str, Any]:
        return {"agent": self.agent.state_dict(), "replay": self.rb.state_dict(),
                "rng": {k: g.bit_generator.state for k, g in self.rngs.items()},
                "noise": self.noise.state.copy(), "config": config_to_dict(self.cfg)}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        if state.get("config") != config_to_dict(self.cfg):
            raise EeslamInputError(None, "checkpoint.algorithm",
                                   "written with other DDPG settings")
        self.agent.load_state_dict(state["agent"])
        self.rb.load_state_dict(state["replay"])
        for k, g in self.rngs.items():
            g.bit_generator.state = state["rng"][k]
        self.noise.state[:] = np.asarray(state["noise"])

    def save_policy(self, path: Path, meta: dict[str, Any]) -> None:
        save_policy(path, self.agent.actor, self.cfg, meta)


def net_for_observation(net: NetConfig, obs_space: Any) -> NetConfig:
    """``net`` with the channel counts, global-view size and extras of the env's observation
    (the observation config decides them; the network follows)."""
    glob = obs_space.spaces.get("global_map") if hasattr(obs_space, "spaces") else None
    extras = obs_space.spaces.get("extras") if hasattr(obs_space, "spaces") else None
    return replace(net, map_channels=int(obs_space["map"].shape[0]),
                   global_channels=0 if glob is None else int(glob.shape[0]),
                   global_cells=0 if glob is None else int(glob.shape[-1]),
                   n_extras=0 if extras is None else int(extras.shape[0]))


def build(node: dict[str, Any], knobs: TrainKnobs, envs: Any, seed: int,
          device: torch.device) -> DdpgAlgorithm:
    """``agent.algorithm`` of ``ddpg_bee`` (CPU: the networks are small; ``device`` unused)."""
    del device
    cfg = ddpg_config_of(node)
    obs_space = getattr(envs, "single_observation_space", None)
    if obs_space is not None:
        n_scan = int(obs_space["scan"].shape[0])
        cells = int(obs_space["map"].shape[-1])
        if n_scan != cfg.net.n_scan or cells != cfg.net.map_cells:
            raise EeslamInputError(None, "agent.obs", f"scan {n_scan} / map {cells} cells != "
                                   f"network {cfg.net.n_scan} / {cfg.net.map_cells}")
        cfg = replace(cfg, net=net_for_observation(cfg.net, obs_space))
    noise = dict(node.get("noise") or {})
    return DdpgAlgorithm(cfg, int(knobs.num_envs), seed, int(node.get("buffer_size", 100_000)),
                         float(noise.get("sigma", 0.15)), float(noise.get("theta", 0.15)),
                         float(noise.get("dt", 1.0)))
