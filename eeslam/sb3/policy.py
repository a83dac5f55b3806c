"""``Sb3Policy``: a saved Stable-Baselines3 model as a harness :class:`~eeslam.policy.Policy`.

``eeslam-run agent=sb3 agent.path=model.zip`` evaluates any SB3 model trained on
``eeslam/ActiveSlam-*`` (``examples/train_sb3.py``) through the one rollout loop, so it is
recorded, scored and tabled like every other method (table row ``agent.method``, default
``SB3``). It acts deterministically on the Gymnasium observation and stays in the
``"explore"`` phase; the run ends at ``max_steps`` or a collision.
"""

from __future__ import annotations

import json
import zipfile
from pathlib import Path
from typing import Any

import numpy as np

from eeslam.errors import EeslamInputError
from eeslam.policy import Decision, PolicyInput
from eeslam.world.base import World

#: The SB3 algorithms ``algo`` may name.
ALGOS = ("ppo", "sac", "td3", "ddpg", "a2c")


def infer_algo(path: Path) -> str:
    """The algorithm of an SB3 zip, from the module of its saved ``policy_class``."""
    try:
        with zipfile.ZipFile(path) as zf:
            data = json.loads(zf.read("data"))
    except (OSError, KeyError, ValueError, zipfile.BadZipFile) as exc:
        raise EeslamInputError(path, "data", f"not a Stable-Baselines3 model zip ({exc})") from None
    module = str(data.get("policy_class", {}).get("__module__", ""))
    parts = module.split(".")
    if len(parts) >= 2 and parts[1] in ALGOS:
        return parts[1]  # sac, td3 (a DDPG zip loads as TD3, its parent class)
    if module == "stable_baselines3.common.policies":  # the on-policy actor-critics
        return "ppo" if "clip_range" in data else "a2c"
    raise EeslamInputError(path, "policy_class", f"cannot tell the algorithm from {module!r}; "
                           f"set agent.algo to one of {', '.join(ALGOS)}")


def load_model(path: str | Path, algo: str = "auto") -> Any:
    """Load an SB3 model (on the CPU) from ``path``; ``algo="auto"`` reads it from the zip.
    Nothing in the file is unpickled by SB3 (:mod:`eeslam.sb3.safe_load`)."""
    p = Path(path)
    if not p.is_file():
        raise EeslamInputError(p, "agent.path", "no such SB3 model file")
    name = infer_algo(p) if algo == "auto" else str(algo).lower()
    if name not in ALGOS:
        raise EeslamInputError(p, "agent.algo", f"must be auto or one of {', '.join(ALGOS)}")
    import stable_baselines3 as sb3

    from eeslam.sb3.safe_load import safe_custom_objects

    cls = getattr(sb3, name.upper())
    # every pickled entry given by us (allow-listed or constant): SB3 unpickles nothing
    objects = safe_custom_objects(p)
    try:
        return cls.load(str(p), device="cpu", custom_objects=objects)
    except Exception as exc:  # noqa: BLE001 - SB3 raises many types for a bad zip
        why = " ".join(f"{type(exc).__name__}: {exc}".split())[:200]
        raise EeslamInputError(p, "model", f"cannot load ({why})") from None


class Sb3Policy:
    """An SB3 model driven by the harness.

    Parameters
    ----------
    path
        The model zip written by ``model.save``.
    algo
        ``"auto"`` (from the zip) or one of :data:`ALGOS`.
    deterministic
        Act with the policy's mean / greedy action (evaluation) rather than a sample.
    """

    name = "sb3"

    def __init__(self, path: str, algo: str = "auto", deterministic: bool = True) -> None:
        self.path = Path(path)
        self.model = load_model(self.path, algo)
        self.deterministic = bool(deterministic)

    def reset(self, world: World, rng: np.random.Generator) -> None:
        del world, rng

    def act(self, inp: PolicyInput) -> Decision:
        action, _ = self.model.predict(inp.obs, deterministic=self.deterministic)
        return Decision(action=np.asarray(action, dtype=np.float32).reshape(2))
