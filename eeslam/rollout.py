"""The one episode loop that drives every policy (agents and baselines alike)."""

from __future__ import annotations

import logging
from collections.abc import Callable
from typing import Any

import numpy as np

from eeslam.errors import EeslamInputError
from eeslam.policy import Policy
from eeslam.types import EpisodeRecord, Pose2D, StepRecord

log = logging.getLogger(__name__)


def run_episode(
    env: Any,
    policy: Policy,
    rng: np.random.Generator,
    max_steps: int,
    on_step: Callable[[StepRecord], None] | None = None,
) -> EpisodeRecord:
    """Run one episode of ``policy`` in ``env`` (an :class:`ActiveSlamEnv`, unwrapped).

    The loop is bounded by ``max_steps`` whatever the policy does. It stops on collision
    (``terminated``), on the env's step limit (``truncated``), or when the policy returns a
    ``stop_reason``.

    Returns
    -------
    EpisodeRecord
        ``termination`` is one of ``"collision"``, ``"map_done"``, ``"step_limit"``,
        ``"max_steps"`` or the policy's own stop reason.
    """
    seed = int(rng.integers(0, 2**31 - 1))
    env.reset(seed=seed)
    policy.reset(env.world, rng)
    steps: list[StepRecord] = []
    termination = "max_steps"
    for _ in range(int(max_steps)):
        decision = policy.act(env.policy_input())
        if decision.stop_reason is not None:
            termination = decision.stop_reason
            break
        action = np.asarray(decision.action, dtype=np.float32)
        if action.shape != (2,) or not np.all(np.isfinite(action)):
            raise EeslamInputError(None, "policy", f"{type(policy).__name__} returned action "
                                   f"{decision.action!r} at step {len(steps)}; expected two "
                                   "finite numbers (a checkpoint with NaN weights?)")
        _obs, reward, terminated, truncated, info = env.step(action)
        rec = StepRecord(
            t_s=float(info["t_s"]),
            pose_true=info["pose_true"],
            pose_est=info["pose_est"],
            action=(float(decision.action[0]), float(decision.action[1])),
            reward=float(reward),
            completeness=float(info["completeness"]),
            collided=bool(info["collided"]),
            phase=decision.phase,
        )
        steps.append(rec)
        if on_step is not None:
            on_step(rec)
        if terminated or truncated:
            termination = str(info.get("termination", "collision" if terminated else "step_limit"))
            break
    start: Pose2D = env.world.start
    log.debug("episode from %s ended after %d steps: %s", start, len(steps), termination)
    return EpisodeRecord(
        steps=tuple(steps),
        final_map=env.slam.occupancy(),
        termination=termination,
        info={"seed": seed, "slam_trajectory": env.slam.trajectory()},
    )
