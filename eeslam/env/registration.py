"""The Gymnasium ids of the harness, registered when ``eeslam`` (or ``eeslam.env``) is imported.

* ``eeslam/ActiveSlam-v0`` — the paper's task as its method "Ours" runs it: Env-1, graph SLAM
  (Cartographer-style), the BEE reward (§3.2), episodes cut at C = 1000 steps (§4.1.2);
* ``eeslam/ActiveSlam-<World>-<Slam>-v0`` for ``World`` in Env1, Env2, Env3 and ``Slam`` in
  Oracle (ground-truth poses, fastest), Graph, Rbpf (GMapping-style) — all with the BEE reward;
* ``eeslam/ActiveSlamCompleteness-v0`` — Env-1, oracle mapping, the plain completeness-gain
  reward (the simplest task, for smoke tests).

Every id takes ``world=``, ``sim=``, ``slam=``, ``reward=`` as names of config files or as
objects (:mod:`eeslam.env.named`), any other :class:`~eeslam.env.active_slam_env.ActiveSlamEnv`
keyword, and ``render_mode="rgb_array" | "human"``; ``gymnasium.make_vec(id, num_envs=n)``
builds the batched :class:`~eeslam.env.vector.BatchActiveSlamEnv` (one ray cast for all robots).
Entry points are strings, so registering imports nothing heavy.
"""

from __future__ import annotations

from typing import Any

from gymnasium.envs.registration import register, registry

ENV_ID = "eeslam/ActiveSlam-v0"
#: Episode bound C of the paper (§4.1.2), the registered ids' step limit.
MAX_EPISODE_STEPS = 1000
#: Registered worlds and SLAM backends: id part -> config name.
WORLDS = {"Env1": "env1", "Env2": "env2", "Env3": "env3"}
SLAMS = {"Oracle": "oracle", "Graph": "graph", "Rbpf": "rbpf"}
_ENTRY = "eeslam.env.named:make_named_env"
_VECTOR_ENTRY = "eeslam.env.named:make_named_vec"


def registered_ids() -> dict[str, dict[str, Any]]:
    """Every id this module registers with its default keywords."""
    steps = {"max_episode_steps": MAX_EPISODE_STEPS}
    ids: dict[str, dict[str, Any]] = {
        ENV_ID: {"world": "env1", "slam": "graph", "reward": "bee", **steps},
        "eeslam/ActiveSlamCompleteness-v0": {"world": "env1", "slam": "oracle",
                                             "reward": "completeness", **steps},
    }
    for w_id, world in WORLDS.items():
        for s_id, slam in SLAMS.items():
            ids[f"eeslam/ActiveSlam-{w_id}-{s_id}-v0"] = {"world": world, "slam": slam,
                                                          "reward": "bee", **steps}
    return ids


def register_all() -> None:
    """Register every id of :func:`registered_ids` that is not registered yet."""
    for env_id, kwargs in registered_ids().items():
        if env_id in registry:
            continue
        register(id=env_id, entry_point=_ENTRY, vector_entry_point=_VECTOR_ENTRY,
                 max_episode_steps=int(kwargs["max_episode_steps"]), kwargs=dict(kwargs))
