"""DDS's learner on the shared harness: dueling double DQN with prioritised replay.

Placed & Castellanos 2020 (D3QN): dueling network (Wang et al. 2016), double-DQN targets
``r + γ (1 - terminated) Q_target(s', argmax_a Q(s', a))`` (van Hasselt et al. 2016; truncation
bootstraps), proportional prioritised replay (Schaul et al. 2016) with importance weights on a
Huber loss, a hard target copy every ``target_update_interval`` updates, ε-greedy acting with ε
decaying linearly over ``epsilon_decay_steps`` env steps. Batched: one forward pass acts for all
envs. ``build(node, knobs, envs, seed, device)`` is ``agent.algorithm`` of ``d3qn_dopt``.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields
from pathlib import Path
from typing import Any

import numpy as np
import torch

from baselines.d3qn.checkpoint import FORMAT
from baselines.d3qn.networks import D3QNModelConfig, action_table, build_qnet, downsample_scan
from baselines.d3qn.replay import PrioritizedReplay, add_batch
from eeslam.errors import EeslamInputError
from eeslam.training.knobs import TrainKnobs
from eeslam.training.safe_io import save_safe

#: The observation keys this learner reads (its state is ``obs["scan"]`` min-pooled): the
#: training envs then compute no map crop (:func:`eeslam.training.run.training_obs_config`).
OBS_KEYS: tuple[str, ...] = ("scan",)


@dataclass(frozen=True)
class D3qnConfig:
    """D3QN hyperparameters (``agent.train.d3qn``; sources in docs/ASSUMPTIONS.md)."""

    buffer_size: int = 200_000
    batch_size: int = 64
    gamma: float = 0.99
    learning_rate: float = 5e-4
    target_update_interval: int = 2_000
    """gradient updates between hard target copies"""
    epsilon_start: float = 1.0
    epsilon_end: float = 0.05
    epsilon_decay_steps: int = 200_000
    per_alpha: float = 0.6
    per_beta_start: float = 0.4
    per_beta_steps: int = 1_000_000
    """env steps over which the importance exponent anneals to 1"""
    grad_clip_norm: float = 10.0
    fused_adam: bool = True


def config_of(node: dict[str, Any]) -> tuple[D3qnConfig, D3QNModelConfig]:
    """``agent.train`` remainder -> (learner config, model config); unknown keys are errors."""
    d = dict(node.get("d3qn") or {})
    model = D3QNModelConfig().to_dict()
    model.update(d.pop("model", {}) or {})
    extra = sorted(set(node) - {"d3qn"})
    if extra:
        raise EeslamInputError(None, f"agent.train.{extra[0]}", "unknown training option")
    known = {f.name for f in fields(D3qnConfig)}
    bad = sorted(set(d) - known)
    if bad:
        raise EeslamInputError(None, f"agent.train.d3qn.{bad[0]}", "unknown D3QN option")
    return D3qnConfig(**d), D3QNModelConfig.from_dict(model)


def epsilon_greedy(greedy: np.ndarray, epsilon: float, n_actions: int,
                   rng: np.random.Generator) -> np.ndarray:
    """``greedy`` action indices with each replaced, with probability ``epsilon``, by a uniform
    one (draws: one uniform per env, then one index per env)."""
    rand = rng.random(greedy.shape[0]) < epsilon
    return np.where(rand, rng.integers(0, n_actions, greedy.shape[0]), greedy)


class D3qn:
    """The :class:`~eeslam.training.algorithm.Algorithm` of DDS."""

    name = "d3qn"

    def __init__(self, cfg: D3qnConfig, mc: D3QNModelConfig, v_max_m_s: float,
                 w_max_rad_s: float, seed: int, device: torch.device | None = None) -> None:
        self.cfg, self.mc = cfg, mc
        self.device = device if device is not None else torch.device("cpu")
        torch.manual_seed(seed)
        self.q = build_qnet(mc).to(self.device)
        self.target = build_qnet(mc).to(self.device)
        self.target.load_state_dict(self.q.state_dict())
        for p in self.target.parameters():
            p.requires_grad_(False)
        fused = cfg.fused_adam or None
        self.opt = torch.optim.Adam(self.q.parameters(), lr=cfg.learning_rate, fused=fused)
        self.replay = PrioritizedReplay(cfg.buffer_size, mc.n_scan, cfg.per_alpha)
        self.table = action_table(mc, v_max_m_s, w_max_rad_s)
        self.rng = np.random.default_rng(np.random.SeedSequence([seed, 0xD3]))
        self.n_updates = 0
        self._last_idx = np.zeros(0, dtype=np.int64)

    def epsilon(self, global_step: int) -> float:
        frac = min(global_step / max(self.cfg.epsilon_decay_steps, 1), 1.0)
        return self.cfg.epsilon_start + frac * (self.cfg.epsilon_end - self.cfg.epsilon_start)

    def _state(self, obs: dict[str, np.ndarray]) -> np.ndarray:
        return downsample_scan(np.asarray(obs["scan"]), self.mc.n_scan)

    @torch.no_grad()
    def greedy(self, s: np.ndarray) -> np.ndarray:
        q = self.q(torch.from_numpy(np.ascontiguousarray(s)).to(self.device))
        return q.argmax(dim=1).cpu().numpy()

    def act(self, obs: dict[str, np.ndarray], explore: bool, global_step: int) -> np.ndarray:
        a = self.greedy(self._state(obs))
        if explore:
            a = epsilon_greedy(a, self.epsilon(global_step), self.table.shape[0], self.rng)
        self._last_idx = a.astype(np.int64)
        return self.table[a]

    def act_epsilon(self, obs: dict[str, np.ndarray], epsilon: float,
                    rng: np.random.Generator) -> np.ndarray:
        """Actions with a fixed ``epsilon`` from ``rng`` (evaluation; nothing is stored)."""
        return self.table[epsilon_greedy(self.greedy(self._state(obs)), epsilon,
                                         self.table.shape[0], rng)]  # type: ignore[no-any-return]

    def warmup_act(self, n: int) -> np.ndarray:
        a = self.rng.integers(0, self.table.shape[0], n)
        self._last_idx = a.astype(np.int64)
        return self.table[a]

    def observe(self, obs: dict[str, np.ndarray], next_obs: dict[str, np.ndarray],
                actions: np.ndarray, rewards: np.ndarray, terminated: np.ndarray,
                done: np.ndarray) -> None:
        del actions, done
        add_batch(self.replay, self._state(obs), self._last_idx, rewards, self._state(next_obs),
                  terminated)

    def update(self, global_step: int) -> dict[str, float]:
        cfg = self.cfg
        frac = min(global_step / max(cfg.per_beta_steps, 1), 1.0)
        beta = cfg.per_beta_start + (1.0 - cfg.per_beta_start) * frac
        b = self.replay.sample(cfg.batch_size, beta, self.rng)
        dev = self.device
        obs, nxt = torch.from_numpy(b.obs).to(dev), torch.from_numpy(b.next_obs).to(dev)
        act = torch.from_numpy(b.action).to(dev)
        with torch.no_grad():
            a_star = self.q(nxt).argmax(dim=1, keepdim=True)
            q_next = self.target(nxt).gather(1, a_star).squeeze(1)
            alive = 1.0 - torch.from_numpy(b.terminated).to(dev)
            y = torch.from_numpy(b.reward).to(dev) + cfg.gamma * alive * q_next
        q = self.q(obs).gather(1, act[:, None]).squeeze(1)
        w = torch.from_numpy(b.weight).to(dev)
        loss = (w * torch.nn.functional.smooth_l1_loss(q, y, reduction="none")).mean()
        self.opt.zero_grad(set_to_none=True)
        loss.backward()
        torch.nn.utils.clip_grad_norm_(self.q.parameters(), cfg.grad_clip_norm)
        self.opt.step()
        self.replay.update_priorities(b.index, (y - q).detach().cpu().numpy())
        self.n_updates += 1
        if self.n_updates % cfg.target_update_interval == 0:
            self.target.load_state_dict(self.q.state_dict())
        return {"losses/td_loss": float(loss.detach()), "losses/q_mean": float(q.detach().mean()),
                "charts/epsilon": self.epsilon(global_step)}

    def state_dict(self) -> dict[str, Any]:
        return {"q": self.q.state_dict(), "target": self.target.state_dict(),
                "opt": self.opt.state_dict(), "replay": self.replay.state_dict(),
                "rng": self.rng.bit_generator.state, "n_updates": self.n_updates,
                "config": asdict(self.cfg), "model_config": self.mc.to_dict()}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        if state.get("config") != asdict(self.cfg) or state.get("model_config") != \
                self.mc.to_dict():
            raise EeslamInputError(None, "checkpoint.algorithm",
                                   "written with other D3QN settings")
        self.q.load_state_dict(state["q"])
        self.target.load_state_dict(state["target"])
        self.opt.load_state_dict(state["opt"])
        self.replay.load_state_dict(state["replay"])
        self.rng.bit_generator.state = state["rng"]
        self.n_updates = int(state["n_updates"])

    def save_policy(self, path: Path, meta: dict[str, Any]) -> None:
        """The ``eeslam-d3qn-v1`` policy file :class:`~baselines.d3qn.policy.D3QNPolicy` loads."""
        save_safe(path, {"format": FORMAT, "model_config": self.mc.to_dict(),
                         "q_net": {k: v.detach().cpu().clone()
                                   for k, v in self.q.state_dict().items()},
                         "train_config": asdict(self.cfg), **meta})


def build(node: dict[str, Any], knobs: TrainKnobs, envs: Any, seed: int,
          device: torch.device) -> D3qn:
    """``agent.algorithm`` of ``d3qn_dopt``: the learner for ``envs``."""
    del knobs
    cfg, mc = config_of(node)
    n_beams = int(envs.single_observation_space["scan"].shape[0])
    if n_beams % mc.n_scan:
        raise EeslamInputError(None, "agent.train.d3qn.model.n_scan",
                               f"{mc.n_scan} does not divide the {n_beams}-beam scan")
    return D3qn(cfg, mc, float(envs.sim_cfg.v_max_m_s), float(envs.sim_cfg.w_max_rad_s), seed,
                device)
