"""``DdpgPolicy``: the trained DDPG actor as a :class:`~eeslam.policy.Policy` (``agent=ddpg_bee``).

It loads ``policy.pt`` once (any world, no retraining), acts deterministically (``μ(s)``, no
noise) and labels the two phases of Table 4: ``"explore"`` until the grid completeness reaches
``explore_threshold``, then ``"exploit"`` (sticky) until it reaches ``exploit_done_threshold`` or
``exploit_max_steps`` control steps have passed in that phase, when it stops the run with
``stop_reason="exploit_done"`` (docs/ASSUMPTIONS.md, "DDPG agent and BEE reward").
"""

from __future__ import annotations

import numpy as np
import torch

from eeslam.agents.checkpoint import load_policy
from eeslam.agents.networks import preprocess_obs
from eeslam.errors import EeslamInputError
from eeslam.paths import resolve_path
from eeslam.policy import Decision, PolicyInput
from eeslam.world.base import World


class DdpgPolicy:
    """The paper's agent at evaluation time.

    Parameters
    ----------
    checkpoint
        ``policy.pt`` written by training (see :mod:`eeslam.agents.checkpoint`).
    explore_threshold
        Completeness at which exploration ends (the paper's 95 %).
    exploit_done_threshold
        Completeness at which exploitation ends the run.
    exploit_max_steps
        Control steps allowed in the exploitation phase (``None``: unbounded).
    """

    name = "ddpg_bee"

    def __init__(
        self,
        checkpoint: str = "pkg://eeslam/checkpoints/ddpg_bee/policy.pt",
        explore_threshold: float = 0.95,
        exploit_done_threshold: float = 0.99,
        exploit_max_steps: int | None = 1000,
    ) -> None:
        torch.set_num_threads(1)
        self.checkpoint = resolve_path(checkpoint, "checkpoint")
        self.actor, self.cfg, self.meta = load_policy(self.checkpoint)
        self.explore_threshold = float(explore_threshold)
        self.exploit_done_threshold = float(exploit_done_threshold)
        self.exploit_max_steps = None if exploit_max_steps is None else int(exploit_max_steps)
        self._phase = "explore"
        self._exploit_steps = 0

    def reset(self, world: World, rng: np.random.Generator) -> None:
        """Start an episode (the world's ground truth is not used)."""
        del world, rng
        self._phase = "explore"
        self._exploit_steps = 0

    def _check(self, obs: dict[str, np.ndarray]) -> None:
        net = self.cfg.net
        shapes = net.obs_shapes()
        for key in shapes:
            if key not in obs:
                raise EeslamInputError(self.checkpoint, f"obs.{key}", "missing from observation")
        if obs["scan"].shape[-1] != net.n_scan:
            raise EeslamInputError(self.checkpoint, "net.n_scan",
                                   f"trained on {net.n_scan} ranges, env gives {obs['scan'].shape}")
        if obs["map"].shape[-1] != net.map_cells:
            raise EeslamInputError(self.checkpoint, "net.map_cells",
                                   f"trained on {net.map_cells}-cell crops, env gives "
                                   f"{obs['map'].shape}")
        if obs["map"].shape[-3] != net.map_channels:
            raise EeslamInputError(self.checkpoint, "net.map_channels",
                                   f"trained on {net.map_channels} map channels, env gives "
                                   f"{obs['map'].shape}")
        for key in ("global_map", "extras"):
            if key in shapes and tuple(obs[key].shape[-len(shapes[key]):]) != shapes[key]:
                raise EeslamInputError(self.checkpoint, f"obs.{key}", f"trained on shape "
                                       f"{shapes[key]}, env gives {obs[key].shape}")

    def actor_action(self, obs: dict[str, np.ndarray]) -> np.ndarray:
        """``μ(s)`` for one observation (float32 ``(2,)``)."""
        self._check(obs)
        x = preprocess_obs(obs, self.cfg.net)
        with torch.no_grad():
            t = {k: torch.from_numpy(v) for k, v in x.items()}
            return self.actor(t).numpy()[0].astype(np.float32)  # type: ignore[no-any-return]

    def phase_step(self, completeness: float) -> str | None:
        """Advance the phase by one control step; the stop reason when the run is over."""
        if self._phase == "explore" and completeness >= self.explore_threshold:
            self._phase = "exploit"
        if self._phase == "exploit":
            self._exploit_steps += 1
            over = (self.exploit_max_steps is not None
                    and self._exploit_steps > self.exploit_max_steps)
            if completeness >= self.exploit_done_threshold or over:
                return "exploit_done"
        return None

    def act(self, inp: PolicyInput) -> Decision:
        """``μ(s_t)`` for the observation in ``inp`` plus the phase label."""
        action = self.actor_action(inp.obs)
        stop = self.phase_step(inp.completeness)
        return Decision(action=action, phase=self._phase, stop_reason=stop)
