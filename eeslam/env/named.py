"""Build an :class:`~eeslam.env.active_slam_env.ActiveSlamEnv` from config *names*.

``gymnasium.make("eeslam/ActiveSlam-v0", world="env2", slam="graph", reward="bee")`` lands here:
each of ``world``, ``sim``, ``slam`` and ``reward`` may be an object or the name of a file of its
config group (``conf/env/env2.yaml``, ``conf/sim/turtlebot3_burger.yaml``, ``conf/slam/graph.yaml``,
``conf/reward/bee.yaml``), instantiated exactly as ``eeslam-run`` does, so the settings have one
source. A ``world`` that names no config but an existing file is read by
:func:`eeslam.world.load.load_world` (ROS map YAML, HouseExpo / TurtleBot3 / plan JSON).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from eeslam.env.active_slam_env import ActiveSlamEnv
from eeslam.errors import EeslamInputError
from eeslam.paths import CONF_DIR
from eeslam.world.base import CALIBRATION_KEY, World, with_calibration

#: The config group (folder of ``conf/``) of each keyword.
GROUPS = {"world": "env", "sim": "sim", "slam": "slam", "reward": "reward"}
_META = ("name", "method")


def known_names(group: str) -> list[str]:
    """The names of a config group (its YAML files' stems), sorted."""
    return sorted(p.stem for p in (CONF_DIR / group).glob("*.yaml"))


def build_named(keyword: str, value: Any) -> Any:
    """``value`` itself unless it is a string naming a config of ``keyword``'s group, which is
    then instantiated (``name``/``method`` keys dropped, and an env node's ``calibration``)."""
    if not isinstance(value, str):
        return value
    group = GROUPS[keyword]
    path = CONF_DIR / group / f"{value}.yaml"
    is_name = value in known_names(group)  # never a path out of conf/ (its _target_ would run)
    if not is_name:
        if keyword == "world" and Path(value).is_file():
            from eeslam.world.load import load_world

            return load_world(value)
        raise EeslamInputError(None, keyword, f"no {group} config named {value!r} (known: "
                               f"{', '.join(known_names(group))})")
    from hydra.utils import instantiate
    from omegaconf import OmegaConf

    node = OmegaConf.to_container(OmegaConf.load(path), resolve=True)
    assert isinstance(node, dict)
    block = node.pop(CALIBRATION_KEY, None) if group == "env" else None
    for key in _META:
        node.pop(key, None)
    built = instantiate(node, _convert_="all")
    return with_calibration(built, block) if block else built


def make_named_env(world: Any = "env1", sim: Any = None, slam: Any = "oracle",
                   reward: Any = "completeness", **kwargs: Any) -> ActiveSlamEnv:
    """An :class:`ActiveSlamEnv` of named (or given) parts; other keywords go to its constructor.

    The keyword defaults are those of ``ActiveSlamEnv`` itself; the registered ids
    (:mod:`eeslam.env.registration`) pass their own.
    """
    built = build_named("world", world)
    if not isinstance(built, World):
        raise EeslamInputError(None, "world", f"did not build a World: {type(built).__name__}")
    return ActiveSlamEnv(built, build_named("sim", sim), build_named("slam", slam),
                         build_named("reward", reward), **kwargs)


def make_named_vec(num_envs: int = 1, world: Any = "env1", sim: Any = None, slam: Any = "oracle",
                   reward: Any = "completeness", **kwargs: Any) -> Any:
    """A :class:`~eeslam.env.vector.BatchActiveSlamEnv` of named parts (``gymnasium.make_vec``).

    ``render_mode`` is not supported by the batch (it renders nothing) and is dropped.
    """
    from eeslam.env.vector import BatchActiveSlamEnv

    kwargs.pop("render_mode", None)
    built = build_named("world", world)
    if not isinstance(built, World):
        raise EeslamInputError(None, "world", f"did not build a World: {type(built).__name__}")
    return BatchActiveSlamEnv(int(num_envs), built, build_named("sim", sim),
                              build_named("slam", slam), build_named("reward", reward), **kwargs)
