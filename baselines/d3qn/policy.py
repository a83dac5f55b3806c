"""DDS — the trained dueling double DQN acting greedily (Placed & Castellanos 2020).

State and actions are those of :mod:`baselines.d3qn.networks`; the network is read from the
checkpoint written by the shared harness (:mod:`baselines.d3qn.algorithm`,
``eeslam-train agent=d3qn_dopt``).
"""

from __future__ import annotations

import numpy as np
import torch

from baselines.d3qn.checkpoint import load_qnet
from baselines.d3qn.networks import action_table, downsample_scan
from eeslam.errors import EeslamInputError
from eeslam.paths import resolve_path
from eeslam.policy import Decision, PolicyInput
from eeslam.world.base import World


class D3QNPolicy:
    """Greedy (or ε-greedy, ``epsilon > 0``) D3QN policy (a :class:`~eeslam.policy.Policy`).

    Parameters
    ----------
    checkpoint
        Path of a ``policy.pt`` (``pkg://eeslam/...``: package data, see
        :func:`eeslam.paths.resolve_path`).
    epsilon
        Probability of a uniformly random action at evaluation (0 = greedy).
    done_threshold, plateau_steps, plateau_min_gain
        The stop rule DDS was trained with: stop (``"map_done"``) once the SLAM map's
        completeness reaches ``done_threshold``, or (``"plateau"``) when it has not risen by
        ``plateau_min_gain`` within ``plateau_steps`` control steps (``None``: off).
    """

    name = "d3qn_dopt"

    def __init__(self, checkpoint: str = "pkg://eeslam/checkpoints/d3qn_dopt/policy.pt",
                 epsilon: float = 0.0, done_threshold: float | None = None,
                 plateau_steps: int | None = None, plateau_min_gain: float = 0.01) -> None:
        if not 0.0 <= epsilon <= 1.0:
            raise EeslamInputError(None, "agent.epsilon", f"must be in [0, 1], got {epsilon}")
        self.checkpoint = resolve_path(checkpoint, "checkpoint")
        self.net, self.model_cfg, _ = load_qnet(self.checkpoint)
        self.epsilon = float(epsilon)
        self.done_threshold = done_threshold
        self.plateau_steps = plateau_steps
        self.plateau_min_gain = float(plateau_min_gain)
        self._plateau = (0.0, 0)
        self._steps = 0
        self._rng = np.random.default_rng(0)
        torch.set_num_threads(1)

    def reset(self, world: World, rng: np.random.Generator) -> None:
        """Take the episode's random stream (only used when ``epsilon > 0``)."""
        del world
        self._rng = rng
        self._plateau, self._steps = (0.0, 0), 0

    def state(self, inp: PolicyInput) -> np.ndarray:
        """Down-sampled scan ``(n_scan,)`` float32 from ``obs["scan"]``."""
        scan = inp.obs.get("scan")
        if scan is None:
            raise EeslamInputError(None, "obs.scan", "the D3QN policy needs the scan observation")
        return downsample_scan(np.asarray(scan), self.model_cfg.n_scan)

    def act(self, inp: PolicyInput) -> Decision:
        """Greedy action of the Q-network."""
        table = action_table(self.model_cfg, inp.v_max_m_s, inp.w_max_rad_s)
        if self.epsilon > 0.0 and self._rng.random() < self.epsilon:
            a = int(self._rng.integers(table.shape[0]))
        else:
            with torch.no_grad():
                q = self.net(torch.from_numpy(self.state(inp))[None, :])
            a = int(torch.argmax(q, dim=1).item())
        return Decision(table[a].copy(), stop_reason=self._stop(float(inp.completeness)))

    def _stop(self, completeness: float) -> str | None:
        """The stop rule (same semantics as the training env's)."""
        if self.done_threshold is not None and completeness >= self.done_threshold:
            return "map_done"
        if self.plateau_steps is None:
            return None
        ref, since = self._plateau
        k, self._steps = self._steps, self._steps + 1
        if completeness - ref >= self.plateau_min_gain:
            self._plateau = (completeness, k)
            return None
        return "plateau" if k - since >= self.plateau_steps else None
