"""``MapScanExtractor``: an SB3 features extractor for the observation of paper Eq. (20).

SB3's default ``CombinedExtractor`` flattens the float32 ``(1, 64, 64)`` map crop into 4,096
inputs of the first MLP layer (SAC/TD3 then take ~0.5 s per update on one core). This one sees
the map through a small CNN — average-pooled by ``map_pool`` (64×64 at 0.1 m → 16×16 at 0.4 m),
two strided convolutions, a linear layer to ``map_features`` — and the scan and the previous
action through a linear layer to ``scan_features``; the two are concatenated
(``features_dim = map_features + scan_features``). Use it with
``policy_kwargs={"features_extractor_class": MapScanExtractor}`` and ``"MultiInputPolicy"``.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from torch import nn


class MapScanExtractor(BaseFeaturesExtractor):
    """CNN over ``obs["map"]`` + linear over ``obs["scan"]`` ⊕ ``obs["prev_action"]``.

    Parameters
    ----------
    observation_space
        The env's ``Dict`` space (keys ``map`` ``(1, C, C)``, ``scan`` ``(n,)``,
        ``prev_action`` ``(2,)``).
    map_pool
        Average-pooling factor applied to the map first (1: none).
    conv_channels
        Channels of the two 3×3, stride-2 convolutions.
    map_features, scan_features
        Widths of the two branches' outputs.
    """

    def __init__(self, observation_space: gym.spaces.Dict, map_pool: int = 4,
                 conv_channels: tuple[int, int] = (16, 32), map_features: int = 64,
                 scan_features: int = 64) -> None:
        super().__init__(observation_space, features_dim=map_features + scan_features)
        map_shape = tuple(observation_space["map"].shape or ())
        n_vec = sum(int(np.prod(observation_space[k].shape or ())) for k in ("scan", "prev_action"))
        c1, c2 = conv_channels
        self.map_net = nn.Sequential(
            nn.AvgPool2d(map_pool) if map_pool > 1 else nn.Identity(),
            nn.Conv2d(map_shape[0], c1, 3, stride=2, padding=1), nn.ReLU(),
            nn.Conv2d(c1, c2, 3, stride=2, padding=1), nn.ReLU(),
            nn.Flatten(),
        )
        with torch.no_grad():
            n_flat = self.map_net(torch.zeros(1, *map_shape)).shape[1]
        self.map_head = nn.Sequential(nn.Linear(n_flat, map_features), nn.ReLU())
        self.vec_net = nn.Sequential(nn.Linear(n_vec, scan_features), nn.ReLU())

    def forward(self, observations: dict[str, torch.Tensor]) -> torch.Tensor:
        m = self.map_head(self.map_net(observations["map"]))
        v = self.vec_net(torch.cat([observations["scan"], observations["prev_action"]], dim=1))
        return torch.cat([m, v], dim=1)
