"""Process numerics of training: flushing subnormal floats (both agents' Adam states)."""

from __future__ import annotations

import contextlib
from collections.abc import Iterator

import numpy as np
import torch


def subnormals_flushed() -> bool:
    """``True`` when this thread's CPU flushes subnormal floats to zero (FTZ/DAZ set)."""
    tiny = np.array([np.finfo(np.float32).smallest_subnormal], dtype=np.float32)
    return bool((tiny * np.float32(1.0))[0] == 0.0)


@contextlib.contextmanager
def flushing_subnormals() -> Iterator[None]:
    """Flush subnormal floats to zero inside the block, then restore the caller's setting.

    Adam's second moments of near-dead units underflow to subnormal floats, which the CPU
    computes ~10x slower (measured: fused Adam 1.8 -> 0.6 ms per step in a real run); flushing
    them is deterministic. The flag is process state that other code (hypothesis, numerics
    tests) relies on, so it is put back on exit.
    """
    before = subnormals_flushed()
    torch.set_flush_denormal(True)
    try:
        yield
    finally:
        torch.set_flush_denormal(before)
