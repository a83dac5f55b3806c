"""What an algorithm gives the harness: acting, storing, updating, and its state."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Protocol

import numpy as np


class Algorithm(Protocol):
    """An off-policy learner driven by :func:`eeslam.training.harness.train_run`.

    Observations are the env's batched dict observation (leading axis = env); actions are the
    env's normalised ``(v, ω)`` rows, float32 ``(n, 2)``. ``state_dict`` holds tensors, arrays
    and plain values only (the harness saves it with :mod:`eeslam.training.safe_io`).
    """

    name: str

    def act(self, obs: dict[str, np.ndarray], explore: bool, global_step: int) -> np.ndarray:
        """Actions for a batch; ``explore=False``: the deterministic policy."""
        ...

    def warmup_act(self, n: int) -> np.ndarray:
        """Actions before ``learning_starts`` (uniform random)."""
        ...

    def observe(self, obs: dict[str, np.ndarray], next_obs: dict[str, np.ndarray],
                actions: np.ndarray, rewards: np.ndarray, terminated: np.ndarray,
                done: np.ndarray) -> None:
        """Store a batch of transitions (``next_obs`` = the real next observation; ``done``
        marks the envs whose episode ended, for per-episode exploration noise)."""
        ...

    def update(self, global_step: int) -> dict[str, float]:
        """One gradient update; returns ``losses/...`` scalars."""
        ...

    def state_dict(self) -> dict[str, Any]:
        """Everything needed to resume exactly."""
        ...

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Inverse of :meth:`state_dict`."""
        ...

    def save_policy(self, path: Path, meta: dict[str, Any]) -> None:
        """Write the evaluation checkpoint (what ``eeslam-run`` loads)."""
        ...
