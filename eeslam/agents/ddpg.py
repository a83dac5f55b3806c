"""DDPG (Lillicrap et al., ICLR 2016) as the paper uses it (Zhao & Hwang 2024, §2.2, §3.1, Table 2).

Critic loss ``L = 1/K Σ (y_i − Q(s_i, a_i))²`` with ``y_i = r_i + γ (1 − terminated_i)
Q'(s_{i+1}, μ'(s_{i+1}))`` (truncated transitions bootstrap), actor loss ``−1/K Σ Q(s_i, μ(s_i))``,
target networks ``θ' ← τ θ + (1 − τ) θ'``.

Table 2 prints the learning rates the other way round from Lillicrap et al. (actor 10⁻³, critic
10⁻⁴, versus actor 10⁻⁴, critic 10⁻³); both are config values and the dataclass defaults follow
the paper (:data:`TABLE2`, ``agent.train.preset=table2``). The shipped configuration
(``conf/agent/ddpg_bee.yaml``) deviates: Lillicrap's learning rates, τ = 0.005, no critic L2, a
small penalty on the actor heads' pre-activations, and the three changes of TD3 (Fujimoto et
al., ICML 2018), each a switch that is off by default: clipped double-Q (``twin_critic``: ``y``
uses the minimum of two target Q heads), delayed policy updates (``policy_delay``: the actor and
the targets move every k-th critic step) and target policy smoothing (``target_noise_std``,
``target_noise_clip``) (docs/ASSUMPTIONS.md).
The L2 regularisation 10⁻² of the critic is Adam's (coupled) ``weight_decay``, i.e. the gradient
of ``(λ/2)‖θ_Q‖²`` added to the critic's gradient, over all critic parameters.
"""

from __future__ import annotations

import copy
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

from eeslam.agents.networks import Actor, Critic, NetConfig


@dataclass(frozen=True)
class DdpgConfig:
    """DDPG hyperparameters (Table 2 where it gives them)."""

    actor_lr: float = 1e-3
    """actor learning rate (Table 2: 10⁻³; Lillicrap: 10⁻⁴)"""
    critic_lr: float = 1e-4
    """critic learning rate (Table 2: 10⁻⁴; Lillicrap: 10⁻³)"""
    critic_l2: float = 1e-2
    """L2 coefficient on the critic, applied as Adam weight_decay"""
    gamma: float = 0.99
    """discount factor"""
    tau: float = 0.001
    """target network soft-update rate"""
    batch_size: int = 64
    """minibatch size"""
    actor_preact_l2: float = 0.0
    """coefficient ``λ_z`` of ``λ_z·mean(z²)`` on the actor heads' pre-activations ``z`` (not in
    the paper; keeps the sigmoid/tanh out of saturation, where ``∂a/∂z → 0`` stops the actor
    from ever leaving ``v = 0``); 0 = plain DDPG"""
    fused_adam: bool = True
    """use torch's fused Adam kernel (about 2× faster on CPU than the default)"""
    twin_critic: bool = False
    """clipped double-Q (Fujimoto et al. 2018, TD3): two critics, the target uses their minimum;
    not in the paper; False = DDPG's single critic"""
    policy_delay: int = 1
    """actor step and target soft updates once every this many critic steps (TD3: 2; DDPG: 1)"""
    target_noise_std: float = 0.0
    """target policy smoothing (TD3): Gaussian noise on ``μ'(s')`` in normalised action units,
    clipped to ``±target_noise_clip`` and then to the action bounds; 0 = DDPG"""
    target_noise_clip: float = 0.5
    """bound of the target smoothing noise"""
    net: NetConfig = field(default_factory=NetConfig)
    """network sizes"""


#: Table 2's DDPG values (``agent.train.preset=table2`` puts them over ``agent.train.ddpg``).
TABLE2: dict[str, float] = {
    "actor_lr": 1e-3, "critic_lr": 1e-4, "critic_l2": 1e-2, "gamma": 0.99, "tau": 1e-3,
    "batch_size": 64, "actor_preact_l2": 0.0, "twin_critic": 0.0, "policy_delay": 1.0,
    "target_noise_std": 0.0,
}
#: The action bounds (v ∈ [0, 1], ω ∈ [−1, 1]).
ACTION_LOW, ACTION_HIGH = (0.0, -1.0), (1.0, 1.0)


def soft_update(targets: Sequence[torch.Tensor], onlines: Sequence[torch.Tensor],
                tau: float) -> None:
    """``θ' ← τ θ + (1 − τ) θ'`` in place on the ``targets`` parameters (one foreach kernel)."""
    with torch.no_grad():
        torch._foreach_lerp_(list(targets), list(onlines), tau)


def td_target(
    rewards: torch.Tensor, terminated: torch.Tensor, q_next: torch.Tensor, gamma: float
) -> torch.Tensor:
    """``y = r + γ (1 − terminated) Q'(s', μ'(s'))``; truncation is not termination."""
    return rewards + gamma * (1.0 - terminated) * q_next


def _adam(params: list[nn.Parameter], lr: float, weight_decay: float, fused: bool):
    return torch.optim.Adam(params, lr=lr, weight_decay=weight_decay, fused=fused or None)


class Ddpg:
    """Online and target actor/critic with their optimizers.

    Parameters
    ----------
    cfg
        Hyperparameters.
    seed
        Seeds the network initialisation (``torch.manual_seed``).
    """

    def __init__(self, cfg: DdpgConfig, seed: int = 0) -> None:
        if cfg.policy_delay < 1:
            raise ValueError(f"policy_delay must be >= 1, got {cfg.policy_delay}")
        self.cfg = cfg
        torch.manual_seed(seed)
        self.actor = Actor(cfg.net)
        self.critic = Critic(cfg.net, n_q=2 if cfg.twin_critic else 1)
        self.actor_target = copy.deepcopy(self.actor)
        self.critic_target = copy.deepcopy(self.critic)
        for p in (*self.actor_target.parameters(), *self.critic_target.parameters()):
            p.requires_grad_(False)
        self._actor_params = list(self.actor.parameters())
        self._critic_params = list(self.critic.parameters())
        self._targets = ((list(self.critic_target.parameters()), self._critic_params),
                         (list(self.actor_target.parameters()), self._actor_params))
        self.actor_opt = _adam(self._actor_params, cfg.actor_lr, 0.0, cfg.fused_adam)
        self.critic_opt = _adam(self._critic_params, cfg.critic_lr, cfg.critic_l2, cfg.fused_adam)
        self.noise_gen = torch.Generator().manual_seed(seed + 1)
        self._low = torch.tensor(ACTION_LOW)
        self._high = torch.tensor(ACTION_HIGH)
        self.n_updates = 0

    @torch.no_grad()
    def act(self, obs: dict[str, np.ndarray]) -> np.ndarray:
        """Deterministic ``μ(s)`` for a preprocessed batch; float32 (B, 2)."""
        t = {k: torch.from_numpy(np.ascontiguousarray(v, dtype=np.float32)) for k, v in obs.items()}
        return self.actor(t).numpy()

    @torch.no_grad()
    def target_q(self, next_obs: dict[str, torch.Tensor]) -> torch.Tensor:
        """``Q'(s', ã)`` with ``ã = μ'(s')`` (+ clipped smoothing noise), the minimum over the
        target critics when there are two."""
        a_next = self.actor_target(next_obs)
        if self.cfg.target_noise_std > 0.0:
            eps = torch.randn(a_next.shape, generator=self.noise_gen) * self.cfg.target_noise_std
            eps = eps.clamp_(-self.cfg.target_noise_clip, self.cfg.target_noise_clip)
            a_next = torch.maximum(torch.minimum(a_next + eps, self._high), self._low)
        qs = self.critic_target.all_q(self.critic_target.encoder(next_obs), a_next)
        return qs[0] if len(qs) == 1 else torch.minimum(qs[0], qs[1])

    def update(self, batch: dict) -> dict[str, float]:
        """One critic step and, every ``policy_delay``-th call, one actor step and the soft
        target updates; returns the losses.

        The actor's gradient is taken at the same critic parameters as the critic's
        (simultaneous steps, as OpenAI Baselines' DDPG does): the critic's state features of
        ``s`` are computed once, and the actor's gradient reaches ``Q`` only through the action.
        """
        obs, actions = batch["obs"], batch["actions"]
        y = td_target(batch["rewards"], batch["terminated"], self.target_q(batch["next_obs"]),
                      self.cfg.gamma)
        features = self.critic.encoder(obs)
        qs = self.critic.all_q(features, actions)
        critic_loss = sum((F.mse_loss(q_i, y) for q_i in qs[1:]), F.mse_loss(qs[0], y))
        q = qs[0]
        self.critic_opt.zero_grad(set_to_none=True)
        critic_loss.backward(inputs=self._critic_params)
        self.n_updates += 1
        out = {"losses/critic": float(critic_loss.detach()),
               "losses/q_mean": float(q.detach().mean())}
        if self.n_updates % self.cfg.policy_delay != 0:
            self.critic_opt.step()
            return out
        z = self.actor.preactivations(obs)
        actor_loss = -self.critic.q_from_features(features.detach(), self.actor.squash(z)).mean()
        if self.cfg.actor_preact_l2 > 0.0:
            actor_loss = actor_loss + self.cfg.actor_preact_l2 * z.square().mean()
        self.actor_opt.zero_grad(set_to_none=True)
        actor_loss.backward(inputs=self._actor_params)
        self.critic_opt.step()
        self.actor_opt.step()
        for target, online in self._targets:
            soft_update(target, online, self.cfg.tau)
        out["losses/actor"] = float(actor_loss.detach())
        return out

    def state_dict(self) -> dict[str, object]:
        """Everything needed to resume training."""
        return {
            "actor": self.actor.state_dict(), "critic": self.critic.state_dict(),
            "actor_target": self.actor_target.state_dict(),
            "critic_target": self.critic_target.state_dict(),
            "actor_opt": self.actor_opt.state_dict(), "critic_opt": self.critic_opt.state_dict(),
            "noise_gen": self.noise_gen.get_state(), "n_updates": self.n_updates,
        }

    def load_state_dict(self, state: dict) -> None:
        self.actor.load_state_dict(state["actor"])
        self.critic.load_state_dict(state["critic"])
        self.actor_target.load_state_dict(state["actor_target"])
        self.critic_target.load_state_dict(state["critic_target"])
        self.noise_gen.set_state(state["noise_gen"])
        self.actor_opt.load_state_dict(state["actor_opt"])
        self.critic_opt.load_state_dict(state["critic_opt"])
        self.n_updates = int(state["n_updates"])


def config_to_dict(cfg: DdpgConfig) -> dict[str, object]:
    """Plain-dict form (stored in checkpoints)."""
    d = asdict(cfg)
    d["net"]["conv_channels"] = list(cfg.net.conv_channels)
    d["net"]["conv_kernels"] = list(cfg.net.conv_kernels)
    return d


def config_from_dict(d: dict) -> DdpgConfig:
    """Inverse of :func:`config_to_dict` (unknown keys raise ``TypeError``)."""
    d = dict(d)
    net = dict(d.pop("net", {}))
    for key in ("conv_channels", "conv_kernels"):
        if key in net:
            net[key] = tuple(int(c) for c in net[key])
    return DdpgConfig(net=NetConfig(**net), **d)
