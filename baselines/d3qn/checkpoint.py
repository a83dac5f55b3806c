"""Reading and writing D3QN checkpoints with errors that name the file and the field."""

from __future__ import annotations

import io
from pathlib import Path
from typing import Any

import torch

from baselines.d3qn.networks import D3QNModelConfig, DuelingQNet, build_qnet
from eeslam.atomic import atomic_write_bytes
from eeslam.errors import EeslamInputError
from eeslam.training.safe_io import load_safe

FORMAT = "eeslam-d3qn-v1"


def save_atomic(obj: dict[str, Any], path: str | Path) -> None:
    """``torch.save`` to a temporary file in the same folder, then rename (never half-written)."""
    buf = io.BytesIO()
    torch.save(obj, buf)
    atomic_write_bytes(Path(path), buf.getvalue())


def read_checkpoint(path: str | Path) -> dict[str, Any]:
    """Load a policy dict, or raise ``EeslamInputError``; read with ``weights_only=True``
    (:func:`eeslam.training.safe_io.load_safe`): a file holding anything but tensors and plain
    values is refused, never executed."""
    p = Path(path)
    data = load_safe(p)
    if data.get("format") != FORMAT:
        raise EeslamInputError(p, "format", f"expected {FORMAT!r}, got {data.get('format')!r}")
    return data


def load_qnet(path: str | Path) -> tuple[DuelingQNet, D3QNModelConfig, dict[str, Any]]:
    """The online Q-network of a checkpoint, its model config and the whole dict."""
    data = read_checkpoint(path)
    try:
        model_cfg = D3QNModelConfig.from_dict(data["model_config"])
    except (KeyError, TypeError, ValueError, IndexError) as exc:
        raise EeslamInputError(path, "model_config", f"missing or malformed ({exc})") from exc
    net = build_qnet(model_cfg)
    state = data.get("q_net")
    if not isinstance(state, dict):
        raise EeslamInputError(path, "q_net", "missing network weights")
    try:
        net.load_state_dict(state, strict=True)
    except RuntimeError as exc:
        raise EeslamInputError(path, "q_net", f"weights do not fit the network ({exc})") from exc
    net.eval()
    return net, model_cfg, data
