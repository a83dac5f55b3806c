"""Uniform experience replay for dict observations (a ring buffer of numpy arrays).

Stores ``(s, a, r, s', terminated)``: ``terminated`` (collision or map done) is kept apart from
truncation (the step limit), so the TD target bootstraps through truncated transitions; ``s'`` of
a finished episode is the env's ``info["final_obs"]``, never the reset observation. Observations
are stored as float16 (the ranges are in [0, 1] and the pooled map is a multiple of 1/32, so a
16-bit float keeps about 3 significant digits, well within the lidar noise); actions and rewards
as float32.
"""

from __future__ import annotations

import numpy as np
import torch

OBS_KEYS = ("scan", "prev_action", "map")


class ReplayBuffer:
    """A fixed-capacity FIFO replay memory.

    Parameters
    ----------
    capacity
        Number of transitions kept (the oldest are overwritten).
    obs_shapes
        Per-key shape of one observation, e.g. ``{"scan": (180,), "prev_action": (2,),
        "map": (1, 16, 16)}``.
    n_action
        Action size.
    """

    def __init__(self, capacity: int, obs_shapes: dict[str, tuple[int, ...]], n_action: int = 2):
        self.capacity = int(capacity)
        self.obs = {k: np.zeros((capacity, *s), dtype=np.float16) for k, s in obs_shapes.items()}
        self.next_obs = {k: np.zeros((capacity, *s), dtype=np.float16)
                         for k, s in obs_shapes.items()}
        self.actions = np.zeros((capacity, n_action), dtype=np.float32)
        self.rewards = np.zeros(capacity, dtype=np.float32)
        self.terminated = np.zeros(capacity, dtype=np.bool_)
        self.pos = 0
        self.size = 0

    def __len__(self) -> int:
        return self.size

    def add(
        self,
        obs: dict[str, np.ndarray],
        next_obs: dict[str, np.ndarray],
        actions: np.ndarray,
        rewards: np.ndarray,
        terminated: np.ndarray,
    ) -> None:
        """Append a batch of ``B`` transitions (leading axis ``B`` on every array)."""
        b = int(np.asarray(rewards).shape[0])
        idx = (self.pos + np.arange(b)) % self.capacity
        for k in self.obs:
            self.obs[k][idx] = obs[k]
            self.next_obs[k][idx] = next_obs[k]
        self.actions[idx] = actions
        self.rewards[idx] = rewards
        self.terminated[idx] = terminated
        self.pos = int((self.pos + b) % self.capacity)
        self.size = int(min(self.size + b, self.capacity))

    def sample(self, batch_size: int, rng: np.random.Generator) -> dict[str, object]:
        """Draw ``batch_size`` transitions uniformly (with replacement) as float32 tensors:
        ``obs`` / ``next_obs`` dicts, ``actions`` (B, 2), ``rewards`` (B,), ``terminated`` (B,)."""
        if self.size == 0:
            raise ValueError("cannot sample from an empty replay buffer")
        idx = rng.integers(0, self.size, size=batch_size)

        def _t(a: np.ndarray) -> torch.Tensor:
            return torch.from_numpy(a[idx].astype(np.float32))

        return {
            "obs": {k: _t(v) for k, v in self.obs.items()},
            "next_obs": {k: _t(v) for k, v in self.next_obs.items()},
            "actions": _t(self.actions),
            "rewards": _t(self.rewards),
            "terminated": _t(self.terminated),
        }

    def state_dict(self) -> dict[str, object]:
        """The filled part and the write position (for resumable checkpoints), as tensors that
        *share* the buffer's memory (``torch.save`` writes them without a copy; serialise the
        result before the next :meth:`add`)."""
        n = self.size

        def _view(a: np.ndarray) -> torch.Tensor:
            return torch.from_numpy(a[:n])

        return {
            "capacity": self.capacity, "pos": self.pos, "size": n,
            "obs": {k: _view(v) for k, v in self.obs.items()},
            "next_obs": {k: _view(v) for k, v in self.next_obs.items()},
            "actions": _view(self.actions), "rewards": _view(self.rewards),
            "terminated": _view(self.terminated),
        }

    def load_state_dict(self, state: dict) -> None:
        """Restore :meth:`state_dict` into a buffer of the same or a larger capacity.

        A larger buffer takes the stored transitions oldest first and goes on writing after
        them; when none had been overwritten yet (stored size = transitions ever added), that
        is exactly the state an uninterrupted run with the larger capacity would have, so a
        run can be resumed with ``buffer_size`` raised to hold all of its experience."""
        stored_capacity, n = int(state["capacity"]), int(state["size"])
        if stored_capacity > self.capacity:
            raise ValueError(f"replay capacity {stored_capacity} > {self.capacity}: a resumed "
                             "buffer can grow, not shrink")
        pos = int(state["pos"])
        grows = stored_capacity < self.capacity
        # chronological order: in a full buffer the oldest transition sits at the write position
        # (at position 0 the stored order already is chronological: no index copy)
        order: np.ndarray | slice = (np.roll(np.arange(n), -pos)
                                     if grows and n == stored_capacity and pos else slice(0, n))
        for k in self.obs:
            self.obs[k][:n] = np.asarray(state["obs"][k])[order]
            self.next_obs[k][:n] = np.asarray(state["next_obs"][k])[order]
        self.actions[:n] = np.asarray(state["actions"])[order]
        self.rewards[:n] = np.asarray(state["rewards"])[order]
        self.terminated[:n] = np.asarray(state["terminated"])[order]
        self.size = n
        self.pos = n % self.capacity if grows else pos
