"""Build the pieces of one run from a composed Hydra config.

Every config group under ``conf/`` is a ``_target_`` node; this module is the only place that
instantiates them (``hydra.utils.instantiate``), so that YAML holds values only and every entry
point (``eeslam-run``, its multiruns, the tests through ``compose``) builds runs the same way.

Keys that describe a node rather than configure its target are removed before instantiating:
``name`` (the group's short name, used in paths) and ``method`` (the table row name) everywhere,
and in the agent node also the training-only sub-nodes (``trainer``, ``train``) and the
observation node ``obs`` (it configures the environment, see :func:`build_obs_config`).
"""

from __future__ import annotations

import importlib
import logging
import sys
from collections.abc import Iterable
from typing import Any

from hydra.errors import HydraException
from hydra.utils import get_class, instantiate
from omegaconf import DictConfig, OmegaConf
from omegaconf.errors import OmegaConfBaseException

from eeslam.errors import EeslamInputError
from eeslam.policy import Policy
from eeslam.world.base import CALIBRATION_KEY, World, with_calibration

log = logging.getLogger(__name__)

#: The environment class :func:`build_env` constructs unless ``cfg.env_class`` names another.
DEFAULT_ENV_CLASS = "eeslam.env.active_slam_env.ActiveSlamEnv"
#: Keys dropped from every node before it is instantiated.
META_KEYS: tuple[str, ...] = ("name", "method")
#: Extra keys dropped from the agent node (training-only or environment-side settings).
AGENT_EXTRA_KEYS: tuple[str, ...] = ("trainer", "algorithm", "train", "obs", "checkpoint_meta")


def node_kwargs(node: Any, drop: Iterable[str] = META_KEYS) -> dict[str, Any]:
    """Return ``node`` as a plain dict without the keys in ``drop`` (interpolations resolved).

    Parameters
    ----------
    node
        A ``DictConfig`` (or mapping) with a ``_target_`` key.
    drop
        Keys to remove before instantiating.
    """
    if isinstance(node, DictConfig):
        data = OmegaConf.to_container(node, resolve=True, throw_on_missing=True)
    else:
        data = dict(node)
    if not isinstance(data, dict):
        raise EeslamInputError(None, "config", f"expected a mapping node, got {type(data)}")
    out: dict[str, Any] = {str(k): v for k, v in data.items()}
    for key in drop:
        out.pop(key, None)
    return out


def _instantiate(node: Any, group: str, drop: Iterable[str] = META_KEYS, **kwargs: Any) -> Any:
    """Instantiate one group node, turning Hydra's errors into :class:`EeslamInputError`."""
    if node is None:
        raise EeslamInputError(None, group, "config group is missing (no default selected)")
    try:
        data = node_kwargs(node, drop)
    except OmegaConfBaseException as exc:
        key = str(getattr(exc, "full_key", None) or "?")
        field = key if key.split(".")[0] == group.split(".")[0] else f"{group}.{key}"
        raise EeslamInputError(None, field, str(exc).splitlines()[0]) from None
    if "_target_" not in data:
        raise EeslamInputError(None, f"{group}._target_", "node has no _target_")
    try:
        return instantiate(data, _convert_="all", **kwargs)
    except EeslamInputError:
        raise
    except HydraException as exc:
        cause = exc.__cause__
        if isinstance(cause, EeslamInputError):
            raise cause from None
        why = " ".join(str(exc).split())  # Hydra's message spans lines
        raise EeslamInputError(None, f"{group}._target_", f"cannot instantiate: {why}") from exc


def build_world(env_cfg: Any) -> World:
    """Instantiate the world of ``cfg.env`` (its ``name`` key is dropped, its ``calibration``
    block goes to :attr:`World.calibration`); a world no run can mean anything in (a 1 x 1 map,
    a 1e6 m cell) is refused (:func:`eeslam.config_rules.check_world`)."""
    from eeslam.config_rules import check_world

    world = _instantiate(env_cfg, "env", (*META_KEYS, CALIBRATION_KEY))
    if not isinstance(world, World):
        raise EeslamInputError(None, "env._target_", f"did not build a World: {type(world)}")
    check_world(world)
    return with_calibration(world, env_cfg.get(CALIBRATION_KEY))


def build_sim_config(cfg: DictConfig) -> Any:
    """Instantiate ``cfg.sim`` (a ``SimConfig``)."""
    return _instantiate(cfg.get("sim"), "sim")


def build_slam(cfg: DictConfig) -> Any:
    """Instantiate ``cfg.slam`` (a :class:`~eeslam.slam.base.SlamBackend`)."""
    return _instantiate(cfg.get("slam"), "slam")


def compose_config(overrides: Iterable[str] = (), config_name: str = "config") -> DictConfig:
    """The packaged Hydra config ``config_name`` (``eeslam/conf``) with ``overrides``, composed
    outside a Hydra app (benches, audits)."""
    from hydra import compose, initialize_config_dir

    from eeslam.paths import CONF_DIR

    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        return compose(config_name, overrides=list(overrides))


def build_reward(cfg: DictConfig) -> Any:
    """Instantiate ``cfg.reward`` (a :class:`~eeslam.env.reward_base.RewardFn`)."""
    return _instantiate(cfg.get("reward"), "reward")


def _default_obs_config() -> Any:
    """The environment's default ``ObsConfig``, wherever the env package defines it."""
    for module in ("eeslam.env.observation", "eeslam.env.active_slam_env", "eeslam.env"):
        try:
            mod = importlib.import_module(module)
        except ImportError:
            continue
        obs_cls = getattr(mod, "ObsConfig", None)
        if obs_cls is not None:
            return obs_cls()
    raise EeslamInputError(None, "obs", "no ObsConfig found in eeslam.env")


def build_obs_config(cfg: DictConfig) -> Any:
    """The observation settings: ``cfg.agent.obs`` if the agent pins them (a trained network
    needs the observation it was trained on), else ``cfg.obs``, else the env's defaults."""
    agent = cfg.get("agent")
    if agent is not None and agent.get("obs") is not None:
        return _instantiate(agent.obs, "agent.obs")
    if cfg.get("obs") is not None:
        return _instantiate(cfg.obs, "obs")
    return _default_obs_config()


def build_env(cfg: DictConfig, world: World | None = None) -> Any:
    """Build the unwrapped :class:`~eeslam.env.active_slam_env.ActiveSlamEnv` of ``cfg``.

    ``cfg.max_steps`` bounds the episode (``max_episode_steps``); ``cfg.map_done_threshold``
    (optional, a completeness in [0, 1]) ends it when the map is complete enough;
    ``cfg.env_class`` (optional) names another class with the same constructor (a wrapper).
    """
    world = build_world(cfg.env) if world is None else world
    class_path = str(cfg.get("env_class") or DEFAULT_ENV_CLASS)
    try:
        env_cls = get_class(class_path)
    except (ImportError, ValueError, HydraException) as exc:
        raise EeslamInputError(None, "env_class", f"cannot import {class_path}: {exc}") from exc
    kwargs: dict[str, Any] = {"max_episode_steps": int(cfg.get("max_steps", 2000))}
    if cfg.get("map_done_threshold") is not None:
        kwargs["map_done_threshold"] = float(cfg.map_done_threshold)
    return env_cls(
        world,
        build_sim_config(cfg),
        build_slam(cfg),
        build_reward(cfg),
        build_obs_config(cfg),
        **kwargs,
    )


def build_policy(cfg: DictConfig, env: Any = None) -> Policy:
    """Instantiate ``cfg.agent`` without its ``name``/``method``/training-only keys.

    ``env`` is accepted for symmetry with the other builders and is not used: policies read
    speed limits and the control period from :class:`~eeslam.policy.PolicyInput`.
    """
    del env
    policy = _instantiate(cfg.get("agent"), "agent", META_KEYS + AGENT_EXTRA_KEYS)
    if not isinstance(policy, Policy):
        raise EeslamInputError(None, "agent._target_", f"{type(policy)} is not a Policy")
    _check_finite_networks(policy, cfg)
    return policy


def _check_finite_networks(policy: Any, cfg: DictConfig) -> None:
    """Refuse a learned policy whose loaded networks hold NaN or infinite weights (they would
    act on garbage, e.g. the argmax of NaN Q-values, instead of failing), naming its file."""
    torch = sys.modules.get("torch")
    if torch is None:  # no learned policy was built
        return
    agent = cfg.get("agent") or {}
    source = agent.get("checkpoint") or agent.get("path")
    nets = [v for v in vars(policy).values() if isinstance(v, torch.nn.Module)]
    model_policy = getattr(getattr(policy, "model", None), "policy", None)  # an SB3 model
    if isinstance(model_policy, torch.nn.Module):
        nets.append(model_policy)
    for net in nets:
        for name, tensor in net.state_dict().items():
            if tensor.is_floating_point() and not bool(torch.isfinite(tensor).all()):
                raise EeslamInputError(source, name, "non-finite network weights (nan/inf)")


def method_name(cfg: DictConfig) -> str:
    """The table row name of the run: ``cfg.method`` (by default ``${agent.method}``), else the
    agent's ``method`` or ``name``."""
    try:
        value = OmegaConf.select(cfg, "method", default=None)
    except Exception:  # an interpolation to a missing agent.method
        value = None
    if value:
        return str(value)
    agent = cfg.get("agent") or {}
    return str(agent.get("method") or agent.get("name") or "unknown")
