"""Checkpoint files of the DDPG agent.

* ``policy.pt`` (shipped, small): the actor's weights, the network config and the observation
  layout it was trained on, written with :func:`save_policy`; :func:`load_policy` validates every
  field and raises :class:`~eeslam.errors.EeslamInputError` naming the file and the field.
  Loaded with ``torch.load(weights_only=True)``: tensors and plain Python values only.
* Resuming a run is the shared harness's (``checkpoint.pt``, :mod:`eeslam.training.safe_io`:
  tensors and plain values only, loaded with ``weights_only=True``).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import torch

from eeslam.agents.ddpg import DdpgConfig, config_from_dict, config_to_dict
from eeslam.agents.networks import Actor
from eeslam.atomic import atomic_write_stream
from eeslam.errors import EeslamInputError
from eeslam.training.safe_io import check_finite_weights

POLICY_FORMAT = "eeslam-ddpg-policy"
POLICY_VERSION = 1


def atomic_torch_save(obj: object, path: Path) -> None:
    """``torch.save`` streamed to a temporary file in the same folder, then renamed over ``path``
    (no in-memory copy: a resume checkpoint holds the whole replay memory)."""
    atomic_write_stream(path, lambda fh: torch.save(obj, fh))


def save_policy(path: Path, actor: Actor, cfg: DdpgConfig, meta: dict[str, Any]) -> None:
    """Write the evaluation checkpoint (actor weights + config + ``meta`` of plain values)."""
    atomic_torch_save(
        {
            "format": POLICY_FORMAT,
            "version": POLICY_VERSION,
            "ddpg_config": config_to_dict(cfg),
            "actor": {k: v.detach().clone() for k, v in actor.state_dict().items()},
            "meta": dict(meta),
        },
        path,
    )


def load_policy(path: str | Path) -> tuple[Actor, DdpgConfig, dict[str, Any]]:
    """Read :func:`save_policy`'s file and rebuild the actor (eval mode).

    Raises
    ------
    EeslamInputError
        Missing or unreadable file, wrong ``format`` / ``version``, a ``ddpg_config`` that does
        not build, or ``actor`` weights that do not fit the network.
    """
    p = Path(path)
    if not p.is_file():
        raise EeslamInputError(p, "checkpoint", "file not found")
    try:
        blob = torch.load(p, map_location="cpu", weights_only=True)
    except Exception as exc:  # noqa: BLE001 - any unpickling failure is a corrupt file
        why = " ".join(str(exc).split())[:200]
        raise EeslamInputError(p, "checkpoint", f"not a readable torch file ({why})") from None
    if not isinstance(blob, dict) or blob.get("format") != POLICY_FORMAT:
        raise EeslamInputError(p, "format", f"expected {POLICY_FORMAT!r}")
    if blob.get("version") != POLICY_VERSION:
        raise EeslamInputError(p, "version",
                               f"expected {POLICY_VERSION}, got {blob.get('version')}")
    try:
        cfg = config_from_dict(blob["ddpg_config"])
        actor = Actor(cfg.net)
    except (KeyError, TypeError, ValueError) as exc:
        raise EeslamInputError(p, "ddpg_config", str(exc)) from exc
    check_finite_weights(p, "actor", blob.get("actor"))
    try:
        actor.load_state_dict(blob["actor"])
    except (KeyError, RuntimeError, TypeError) as exc:
        raise EeslamInputError(p, "actor", f"weights do not fit the network: {exc}") from exc
    actor.eval()
    meta = blob.get("meta", {})
    return actor, cfg, dict(meta) if isinstance(meta, dict) else {}
