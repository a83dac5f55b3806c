"""Proportional prioritised experience replay (Schaul et al. 2016).

Transition ``i`` is drawn with probability ``p_i^alpha / sum_k p_k^alpha`` (stratified over the
batch) and weighted by ``(N * P(i))^(-beta) / max_j w_j``. New transitions get the largest
priority seen so far. Priorities live in a sum tree (:mod:`baselines.d3qn.sum_tree`): a minibatch
is drawn and re-prioritised in O(B log N) — a cumulative sum over a full 2·10^5 buffer cost
1.5 ms per update, a quarter of the update (``make bench``, docs/ASSUMPTIONS.md).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from baselines.d3qn.sum_tree import find_prefix, leaf_count, rebuild, set_leaves


@dataclass(frozen=True)
class Batch:
    """A sampled minibatch; arrays have leading dimension ``B``."""

    obs: np.ndarray
    action: np.ndarray
    reward: np.ndarray
    next_obs: np.ndarray
    terminated: np.ndarray
    weight: np.ndarray
    index: np.ndarray


class PrioritizedReplay:
    """Ring buffer with proportional priorities; ``terminated`` (not truncated) is stored."""

    def __init__(self, capacity: int, obs_dim: int, alpha: float = 0.6, eps: float = 1e-6) -> None:
        self.capacity = int(capacity)
        self.alpha = float(alpha)
        self.eps = float(eps)
        self.obs = np.zeros((self.capacity, obs_dim), dtype=np.float32)
        self.next_obs = np.zeros((self.capacity, obs_dim), dtype=np.float32)
        self.action = np.zeros(self.capacity, dtype=np.int64)
        self.reward = np.zeros(self.capacity, dtype=np.float32)
        self.terminated = np.zeros(self.capacity, dtype=np.float32)
        self.tree = np.zeros(2 * leaf_count(self.capacity), dtype=np.float64)
        self.priority = self.tree[self.tree.shape[0] // 2:][: self.capacity]  # the leaves (view)
        self.max_priority = 1.0
        self.pos = 0
        self.size = 0

    def add(self, obs: np.ndarray, action: int, reward: float, next_obs: np.ndarray,
            terminated: bool) -> None:
        """Store one transition with the current maximal priority."""
        i = self.pos
        self.obs[i] = obs
        self.next_obs[i] = next_obs
        self.action[i] = action
        self.reward[i] = reward
        self.terminated[i] = float(terminated)
        set_leaves(self.tree, np.array([i]), np.array([self.max_priority**self.alpha]))
        self.pos = (i + 1) % self.capacity
        self.size = min(self.size + 1, self.capacity)

    def sample(self, batch_size: int, beta: float, rng: np.random.Generator) -> Batch:
        """Stratified proportional sample of ``batch_size`` transitions."""
        if self.size == 0:
            raise ValueError("cannot sample from an empty replay buffer")
        total = float(self.tree[1])
        u = (np.arange(batch_size) + rng.random(batch_size)) * (total / batch_size)
        idx = find_prefix(self.tree, u, self.size)
        prob = self.priority[idx] / total
        w = (self.size * prob) ** (-beta)
        w = w / w.max()
        return Batch(self.obs[idx], self.action[idx], self.reward[idx], self.next_obs[idx],
                     self.terminated[idx], w.astype(np.float32), idx)

    def update_priorities(self, index: np.ndarray, td_error: np.ndarray) -> None:
        """Set priorities ``|td| + eps`` (raised to ``alpha``) of the sampled transitions."""
        pr = np.abs(np.asarray(td_error, dtype=np.float64)) + self.eps
        set_leaves(self.tree, np.asarray(index, dtype=np.int64), pr**self.alpha)
        self.max_priority = max(self.max_priority, float(pr.max()))

    def state_dict(self) -> dict[str, object]:
        """Everything needed to resume exactly."""
        n = self.size
        return {"obs": self.obs[:n].copy(), "next_obs": self.next_obs[:n].copy(),
                "action": self.action[:n].copy(), "reward": self.reward[:n].copy(),
                "terminated": self.terminated[:n].copy(), "priority": self.priority[:n].copy(),
                "max_priority": self.max_priority, "pos": self.pos, "size": n}

    def load_state_dict(self, d: dict[str, object]) -> None:
        """Inverse of :meth:`state_dict`."""
        n = int(d["size"])  # type: ignore[call-overload]
        for k in ("obs", "next_obs", "action", "reward", "terminated", "priority"):
            getattr(self, k)[:n] = np.asarray(d[k])
        self.priority[n:] = 0.0
        rebuild(self.tree)
        self.max_priority = float(d["max_priority"])  # type: ignore[arg-type]
        self.pos = int(d["pos"])  # type: ignore[call-overload]
        self.size = n


def add_batch(replay: PrioritizedReplay, obs: np.ndarray, action: np.ndarray, reward: np.ndarray,
              next_obs: np.ndarray, terminated: np.ndarray) -> None:
    """Store ``B`` transitions at once (each with the current maximal priority); the same
    state as ``B`` calls of :meth:`PrioritizedReplay.add` in order."""
    b = int(np.asarray(reward).shape[0])
    idx = (replay.pos + np.arange(b)) % replay.capacity
    replay.obs[idx] = obs
    replay.next_obs[idx] = next_obs
    replay.action[idx] = action
    replay.reward[idx] = reward
    replay.terminated[idx] = np.asarray(terminated, dtype=np.float32)
    set_leaves(replay.tree, idx.astype(np.int64), np.full(b, replay.max_priority**replay.alpha))
    replay.pos = int((replay.pos + b) % replay.capacity)
    replay.size = int(min(replay.size + b, replay.capacity))
