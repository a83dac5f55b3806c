"""Actor and critic networks for the state of Eq. 20, ``s_t = [o, a_{t−1}, m]``.

* ``o``: 180 lidar ranges (every second beam of 360, divided by ``range_max``; no return = 1);
* ``a_{t−1}``: the previous normalised action ``(v, ω)``;
* ``m``: the current occupancy map as a robot-centred, heading-aligned crop ``(1, C, C)``
  (unknown 0.5, free 0, occupied 1), produced by the env.

The paper does not say how the map enters the network. We average-pool the crop by
``map_pool`` (64 × 64 at 0.1 m → 16 × 16 at 0.4 m, done once in :func:`preprocess_obs`, so the
replay memory stores the small map) and encode it with a two-layer CNN whose kernels do not
overlap (kernel = stride, 4 then 2: a 4 × 4 grid of 1.6 m patches, then 2 × 2 of 3.2 m),
computed as reshapes and matrix products (:class:`PatchConv`) because torch's CPU convolution
backward costs more than the rest of a DDPG update; its features are
concatenated with an MLP embedding of ``[o, a_{t−1}]`` (docs/ASSUMPTIONS.md). The actor's heads
are bounded: ``v = sigmoid(·) ∈ [0, 1]`` (forward only, §3.3), ``ω = tanh(·) ∈ [−1, 1]``. The last
layers start uniform in ±3·10⁻³ as in Lillicrap et al.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn


@dataclass(frozen=True)
class NetConfig:
    """Network sizes (all stored in the checkpoint so a policy can be rebuilt from it)."""

    n_scan: int = 180
    """number of lidar ranges in the state"""
    n_action: int = 2
    """action size (v, ω)"""
    map_cells: int = 64
    """side of the env's map crop (cells)"""
    map_pool: int = 4
    """average-pooling factor applied to the crop before the CNN"""
    conv_kernels: tuple[int, int] = (4, 2)
    """kernel (= stride) of the two convolutions"""
    conv_channels: tuple[int, int] = (16, 32)
    """channels of the two convolutions"""
    map_features: int = 64
    """size of the map embedding"""
    hidden: int = 256
    """width of the hidden layers"""
    map_channels: int = 1
    """channels of the local map (1: the single-channel map; more: binary map layers)"""
    map_pool_mode: str = "mean"
    """how the crop is pooled by ``map_pool``: ``"mean"`` (v10) or ``"max"`` (map layers: a
    one-cell wall or frontier survives pooling)"""
    global_channels: int = 0
    """channels of the global view (0: none)"""
    global_cells: int = 0
    """side of the global view (cells)"""
    n_extras: int = 0
    """scalars of ``"extras"`` (completeness, phase) joining the scan MLP"""

    @property
    def pooled_cells(self) -> int:
        return self.map_cells // self.map_pool

    def obs_shapes(self) -> dict[str, tuple[int, ...]]:
        """Per-key shapes of one preprocessed observation (what the replay stores)."""
        k = self.pooled_cells
        out: dict[str, tuple[int, ...]] = {"scan": (self.n_scan,), "prev_action": (self.n_action,),
                                           "map": (self.map_channels, k, k)}
        if self.global_channels:
            out["global_map"] = (self.global_channels, self.global_cells, self.global_cells)
        if self.n_extras:
            out["extras"] = (self.n_extras,)
        return out


def preprocess_obs(obs: dict[str, np.ndarray], net: NetConfig) -> dict[str, np.ndarray]:
    """Batch an env observation for the networks.

    Parameters
    ----------
    obs
        ``"scan"`` (B, n) or (n,), ``"prev_action"`` (B, 2) or (2,), ``"map"`` (B, L, C, C) or
        (L, C, C); optional ``"global_map"`` (B, L', g, g) and ``"extras"`` (B, e); float32.
    net
        The network config: ``map_pool`` ``p`` (``C`` must be divisible by it) and
        ``map_pool_mode``; the optional keys are kept when the network reads them.

    Returns
    -------
    dict
        float32 ``"scan"`` (B, n), ``"prev_action"`` (B, 2), ``"map"`` (B, L, C/p, C/p) and the
        optional keys unchanged.
    """
    single = np.asarray(obs["scan"]).ndim == 1
    out = {key: np.asarray(obs[key], dtype=np.float32)[None] if single
           else np.asarray(obs[key], dtype=np.float32) for key in net.obs_shapes()}
    m, p = out["map"], net.map_pool
    b, ch, c, _ = m.shape
    k = c // p
    blocks = m.reshape(b, ch, k, p, k, p)
    out["map"] = (blocks.max(axis=(3, 5)) if net.map_pool_mode == "max"
                  else blocks.mean(axis=(3, 5), dtype=np.float32))
    return out


class PatchConv(nn.Module):
    """A 2-D convolution with ``kernel = stride = k`` and no padding on channels-last input.

    Input (B, H, W, C_in) with H, W divisible by ``k``; output (B, H/k, W/k, C_out). Identical
    to ``nn.Conv2d(C_in, C_out, k, stride=k)`` with the weight laid out as
    ``lin.weight.view(C_out, C_in, k, k)``. The patches are gathered pixel-major (``k, k, C_in``,
    channels innermost, so the copy moves runs of ``C_in`` values) and the small weight is
    permuted to match on every call; the stored layout stays Conv2d's.
    """

    def __init__(self, c_in: int, c_out: int, k: int) -> None:
        super().__init__()
        self.k = k
        self.lin = nn.Linear(c_in * k * k, c_out)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        b, h, w, c = x.shape
        k = self.k
        x = x.reshape(b, h // k, k, w // k, k, c).transpose(2, 3)
        weight = self.lin.weight.view(-1, c, k, k).permute(0, 2, 3, 1).reshape(-1, k * k * c)
        return F.linear(x.reshape(b, h // k, w // k, k * k * c), weight, self.lin.bias)


class StateEncoder(nn.Module):
    """``[o, a_{t−1}]`` MLP features concatenated with CNN features of the map."""

    def __init__(self, cfg: NetConfig) -> None:
        super().__init__()
        (k1, k2), (c1, c2) = cfg.conv_kernels, cfg.conv_channels
        side = cfg.pooled_cells
        if side % (k1 * k2) != 0:
            raise ValueError(f"pooled map side {side} is not divisible by {k1} * {k2}")
        out_side = side // (k1 * k2)
        self.conv1 = PatchConv(cfg.map_channels, c1, k1)
        self.conv2 = PatchConv(c1, c2, k2)
        self.map_fc = nn.Linear(c2 * out_side * out_side, cfg.map_features)
        self.mlp = nn.Sequential(nn.Linear(cfg.n_scan + cfg.n_action + cfg.n_extras,
                                           cfg.hidden), nn.ReLU())
        self.out_features = cfg.hidden + cfg.map_features
        self.n_extras = cfg.n_extras
        self.global_net: nn.ModuleDict | None = None
        if cfg.global_channels:           # the same two patch convolutions over the global view
            if cfg.global_cells % (k1 * k2) != 0:
                raise ValueError(f"global view side {cfg.global_cells} is not divisible by "
                                 f"{k1} * {k2}")
            g_side = cfg.global_cells // (k1 * k2)
            self.global_net = nn.ModuleDict({
                "conv1": PatchConv(cfg.global_channels, c1, k1), "conv2": PatchConv(c1, c2, k2),
                "fc": nn.Linear(c2 * g_side * g_side, cfg.map_features)})
            self.out_features += cfg.map_features

    def forward(self, obs: dict[str, torch.Tensor]) -> torch.Tensor:
        parts = [obs["scan"], obs["prev_action"]]
        if self.n_extras:
            parts.append(obs["extras"])
        x = obs["map"].permute(0, 2, 3, 1)
        x = torch.relu(self.conv2(torch.relu(self.conv1(x))))
        feats = [self.mlp(torch.cat(parts, dim=-1)), torch.relu(self.map_fc(x.flatten(1)))]
        if self.global_net is not None:
            g = self.global_net
            y = obs["global_map"].permute(0, 2, 3, 1)
            y = torch.relu(g["conv2"](torch.relu(g["conv1"](y))))
            feats.append(torch.relu(g["fc"](y.flatten(1))))
        return torch.cat(feats, dim=-1)


def _init_last(layer: nn.Linear, bound: float = 3e-3) -> None:
    nn.init.uniform_(layer.weight, -bound, bound)
    nn.init.uniform_(layer.bias, -bound, bound)


class Actor(nn.Module):
    """``μ(s)``: returns (B, 2) actions, ``v ∈ [0, 1]`` (sigmoid), ``ω ∈ [−1, 1]`` (tanh)."""

    def __init__(self, cfg: NetConfig) -> None:
        super().__init__()
        self.encoder = StateEncoder(cfg)
        self.body = nn.Sequential(nn.Linear(self.encoder.out_features, cfg.hidden), nn.ReLU())
        self.head = nn.Linear(cfg.hidden, cfg.n_action)
        _init_last(self.head)

    def preactivations(self, obs: dict[str, torch.Tensor]) -> torch.Tensor:
        """The heads' inputs ``z`` (B, 2) before the sigmoid / tanh."""
        return self.head(self.body(self.encoder(obs)))

    @staticmethod
    def squash(z: torch.Tensor) -> torch.Tensor:
        """``(sigmoid(z_v), tanh(z_ω))`` (B, 2)."""
        return torch.cat([torch.sigmoid(z[:, :1]), torch.tanh(z[:, 1:])], dim=-1)

    def forward(self, obs: dict[str, torch.Tensor]) -> torch.Tensor:
        return self.squash(self.preactivations(obs))


class Critic(nn.Module):
    """``Q(s, a)``: returns (B,) values; the action joins after the state encoder.

    ``n_q = 2`` gives the twin critic of clipped double-Q learning: two bodies and heads on one
    shared state encoder (as DrQ-v2 shares its image encoder between the two Q heads);
    :meth:`forward` and :meth:`q_from_features` return the first, :meth:`all_q` every one.
    """

    def __init__(self, cfg: NetConfig, n_q: int = 1) -> None:
        super().__init__()
        self.encoder = StateEncoder(cfg)
        self.bodies = nn.ModuleList(nn.Sequential(
            nn.Linear(self.encoder.out_features + cfg.n_action, cfg.hidden), nn.ReLU(),
            nn.Linear(cfg.hidden, cfg.hidden), nn.ReLU(),
        ) for _ in range(n_q))
        heads = [nn.Linear(cfg.hidden, 1) for _ in range(n_q)]
        for head in heads:
            _init_last(head)
        self.heads = nn.ModuleList(heads)

    def forward(self, obs: dict[str, torch.Tensor], action: torch.Tensor) -> torch.Tensor:
        return self.q_from_features(self.encoder(obs), action)

    def q_from_features(self, features: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        """The first ``Q`` from precomputed state features (B, F) and actions (B, 2)."""
        return self.heads[0](self.bodies[0](torch.cat([features, action], dim=-1))).squeeze(-1)

    def all_q(self, features: torch.Tensor, action: torch.Tensor) -> list[torch.Tensor]:
        """Every head's ``Q`` (B,) from state features and actions."""
        x = torch.cat([features, action], dim=-1)
        return [h(b(x)).squeeze(-1) for b, h in zip(self.bodies, self.heads)]
