"""Checkpoint files that cannot execute code when loaded.

Everything is converted to tensors, plain numbers, strings, lists and dicts before
``torch.save``; :func:`load_safe` reads with ``torch.load(weights_only=True)``, which refuses
any other pickled object (a planted ``__reduce__`` payload raises instead of running). NumPy
arrays travel as tensors and come back as arrays (:func:`to_safe` / :func:`from_safe`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import torch

from eeslam.atomic import atomic_write_stream
from eeslam.errors import EeslamInputError

_ARRAY_TAG = "__ndarray__"


def to_safe(obj: Any) -> Any:
    """``obj`` with NumPy arrays/scalars replaced by tensors / Python numbers (recursively)."""
    if isinstance(obj, np.ndarray):
        return {_ARRAY_TAG: torch.from_numpy(np.ascontiguousarray(obj))}
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, dict):
        return {k: to_safe(v) for k, v in obj.items()}   # int keys (optimizer state) kept
    if isinstance(obj, list | tuple):
        return [to_safe(v) for v in obj]
    return obj


def from_safe(obj: Any) -> Any:
    """Inverse of :func:`to_safe` (tagged tensors back to arrays)."""
    if isinstance(obj, dict):
        if set(obj) == {_ARRAY_TAG}:
            return obj[_ARRAY_TAG].numpy()
        return {k: from_safe(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [from_safe(v) for v in obj]
    return obj


def save_safe(path: Path, obj: dict[str, Any]) -> None:
    """Write ``to_safe(obj)`` atomically (temporary file in the same folder, then rename)."""
    safe = to_safe(obj)
    atomic_write_stream(Path(path), lambda fh: torch.save(safe, fh))


def load_safe(path: Path, field: str = "checkpoint") -> dict[str, Any]:
    """Read a :func:`save_safe` file with ``weights_only=True``; ``EeslamInputError`` naming
    the file when it is missing, unreadable or holds anything but tensors and plain values."""
    p = Path(path)
    if not p.is_file():
        raise EeslamInputError(p, field, "file does not exist")
    try:
        data = torch.load(p, map_location="cpu", weights_only=True)
    except Exception as exc:  # noqa: BLE001 - any unpickling refusal is a bad file
        why = " ".join(str(exc).split())[:200]
        raise EeslamInputError(p, field, f"not a safe eeslam checkpoint ({why})") from None
    if not isinstance(data, dict):
        raise EeslamInputError(p, field, f"expected a dict, got {type(data).__name__}")
    return from_safe(data)  # type: ignore[no-any-return]


def check_finite_weights(path: Path, field: str, state: Any) -> None:
    """Refuse network weights (a ``state_dict``) holding NaN or infinity, naming the tensor:
    such a policy acts on garbage (a NaN Q-value's argmax, a NaN action) instead of failing."""
    if not isinstance(state, dict):
        return
    for name, value in state.items():
        if (isinstance(value, torch.Tensor) and value.is_floating_point()
                and not bool(torch.isfinite(value).all())):
            raise EeslamInputError(path, f"{field}.{name}", "non-finite weights (nan/inf)")
