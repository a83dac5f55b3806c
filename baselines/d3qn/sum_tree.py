"""A sum tree over transition priorities: O(B log N) proportional sampling and updates.

Leaves ``[cap, 2 cap)`` of ``tree`` hold the priorities (``cap`` a power of two); every inner
node ``k`` is ``tree[2k] + tree[2k + 1]``, recomputed from its children on every write, so the
tree is a pure function of its leaves (a rebuilt tree equals an incrementally updated one, bit
for bit — what exact resume needs). Compiled with numba; the loops run over a minibatch.
"""

from __future__ import annotations

import numba
import numpy as np


def leaf_count(capacity: int) -> int:
    """The smallest power of two ``>= capacity``."""
    return 1 << max(int(capacity) - 1, 0).bit_length()


@numba.njit(cache=True)
def set_leaves(tree: np.ndarray, index: np.ndarray, value: np.ndarray) -> None:
    """``tree[cap + index[i]] = value[i]`` and every ancestor re-summed (in place)."""
    cap = tree.shape[0] // 2
    for i in range(index.shape[0]):
        k = cap + index[i]
        tree[k] = value[i]
        k //= 2
        while k >= 1:
            tree[k] = tree[2 * k] + tree[2 * k + 1]
            k //= 2


@numba.njit(cache=True)
def rebuild(tree: np.ndarray) -> None:
    """Every inner node re-summed from the leaves (in place)."""
    for k in range(tree.shape[0] // 2 - 1, 0, -1):
        tree[k] = tree[2 * k] + tree[2 * k + 1]


@numba.njit(cache=True)
def find_prefix(tree: np.ndarray, mass: np.ndarray, size: int) -> np.ndarray:
    """Leaf ``i`` with ``sum(p[:i]) <= mass < sum(p[:i + 1])`` per query (``< size``)."""
    cap = tree.shape[0] // 2
    out = np.empty(mass.shape[0], dtype=np.int64)
    for q in range(mass.shape[0]):
        u = mass[q]
        k = 1
        while k < cap:
            left = 2 * k
            if u < tree[left]:
                k = left
            else:
                u -= tree[left]
                k = left + 1
        out[q] = min(k - cap, size - 1)
    return out
