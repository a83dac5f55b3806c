"""``train(cfg)``: the entry of ``eeslam-train agent=ddpg_bee …`` and ``agent=d3qn_dopt …``.

1. Split ``cfg.agent.train`` into the shared knobs (:class:`~eeslam.training.knobs.TrainKnobs`),
   the optional training-only ``slam`` / ``reward`` nodes (they replace ``cfg.slam`` /
   ``cfg.reward`` for training and validation), the optional ``worlds`` node (the per-episode
   training worlds, :func:`~eeslam.world.sampler.plan_sampler`; training envs only) and the
   algorithm's own node.
2. The run folder (``cfg.run_dir``, else Hydra's ``results/train/<agent>/seed=<k>``): when it
   holds a checkpoint, the stored ``config.yaml`` must equal the requested settings except for
   :data:`~eeslam.training.knobs.RESUMABLE_KEYS`, else exit 2 naming the differing keys.
3. Build the batched training envs, the validation envs and ``cfg.agent.algorithm`` (a dotted
   path to ``build(node, knobs, envs, seed, device) -> Algorithm``), run
   :func:`~eeslam.training.harness.train_run`, draw the curves, write ``summary.json`` and, when
   the run is finished and ``ship_dir`` is set, copy :data:`SHIPPED` there (``pkg://eeslam/…``:
   into the package, :func:`eeslam.paths.resolve_path`).
"""

from __future__ import annotations

import inspect
import json
import logging
import re
import shutil
from pathlib import Path
from typing import Any

import torch
from omegaconf import DictConfig, OmegaConf

from eeslam.atomic import atomic_write_json, atomic_write_text
from eeslam.errors import EeslamInputError
from eeslam.identity import (
    PRESENTATION_KEYS,
    describe_diff,
    settings_diff,
    settings_of,
    stored_settings,
)
from eeslam.paths import resolve_path
from eeslam.provenance import run_meta
from eeslam.training.curves import plot_training_curves
from eeslam.training.harness import CHECKPOINT, train_run
from eeslam.training.knobs import RESUMABLE_KEYS, TrainKnobs, knobs_from

log = logging.getLogger(__name__)

PROVENANCE = "provenance.json"

SHIPPED = ("policy.pt", "config.yaml", "train_log.csv", "eval_log.csv", "training_curves.png",
           "summary.json")
ENV_NODES = ("slam", "reward", "worlds")


def run_dir_of(cfg: DictConfig) -> Path:
    """``cfg.run_dir`` if set, else Hydra's output dir, else ``results/train/<name>/seed=<k>``."""
    if cfg.get("run_dir"):
        return Path(str(cfg.run_dir))
    try:
        from hydra.core.hydra_config import HydraConfig

        return Path(HydraConfig.get().runtime.output_dir)
    except (ImportError, ValueError):
        return Path("results") / "train" / str(cfg.agent.name) / f"seed={int(cfg.seed)}"


def check_resume(cfg: DictConfig, out_dir: Path, knobs: TrainKnobs) -> bool:
    """``True`` when ``out_dir`` holds a run to resume; refuses one made with other settings
    (or of unknown settings), and a fresh start over a folder that holds a run."""
    if not (out_dir / CHECKPOINT).is_file():
        return False
    ignore = (*PRESENTATION_KEYS, *RESUMABLE_KEYS)
    if not knobs.resume:
        raise EeslamInputError(out_dir / CHECKPOINT, "agent.train.resume",
                               "false, but this folder holds a run: choose another run_dir")
    stored = stored_settings(out_dir / "config.yaml", ignore)
    if stored is None:
        raise EeslamInputError(out_dir / "config.yaml", "config",
                               "missing or unreadable: cannot check the settings of the run")
    diff = settings_diff(stored, settings_of(cfg, ignore))
    if diff:
        raise EeslamInputError(out_dir / "config.yaml", describe_diff(diff),
                               "differ from the stored run; resume refused (use another run_dir)")
    return True


def record_provenance(out_dir: Path, resuming: bool, overrides: list[str]) -> list[str]:
    """Write ``provenance.json`` (:func:`eeslam.provenance.run_meta` of this start plus one
    ``{git_sha, started_unix_s}`` segment per start or resume of the run) and return the commits
    of every segment. The settings check cannot see the code: a resume under another commit is
    allowed but logged, and the run's summary lists every commit that wrote it."""
    path = out_dir / PROVENANCE
    segments: list[dict[str, Any]] = []
    if resuming:  # a run from before this record, or an unreadable one: code unknown
        try:
            segments = [dict(s) for s in json.loads(path.read_text(encoding="utf-8"))["segments"]]
        except (OSError, ValueError, KeyError, TypeError):
            segments = [{"git_sha": "unknown", "started_unix_s": None}]
    meta = run_meta(overrides)
    if segments and segments[-1].get("git_sha") != meta["git_sha"]:
        log.warning("resuming %s, written by code %s, under code %s: the result mixes both",
                    out_dir, segments[-1].get("git_sha"), meta["git_sha"])
    segments.append({"git_sha": meta["git_sha"], "started_unix_s": meta["started_unix_s"]})
    atomic_write_json(path, {**meta, "segments": segments})
    return [str(s.get("git_sha")) for s in segments]


def _env_cfg(cfg: DictConfig, extra: dict[str, Any]) -> DictConfig:
    """``cfg`` with the training-only ``slam`` / ``reward`` nodes swapped in."""
    out = OmegaConf.create(OmegaConf.to_container(cfg, resolve=True))
    assert isinstance(out, DictConfig)
    for key in ("slam", "reward"):
        if extra.get(key) is not None:
            out[key] = extra[key]
    out["train_worlds"] = extra.get("worlds")      # agent.train.worlds (None: cfg.env only)
    return out


def split_train_config(cfg: DictConfig) -> tuple[DictConfig, TrainKnobs, dict[str, Any]]:
    """``cfg`` -> (the env config with ``agent.train``'s training-only ``slam`` / ``reward`` /
    ``worlds`` swapped in, the shared knobs, the algorithm's remaining ``agent.train`` node)."""
    node = OmegaConf.to_container(cfg.agent.get("train") or {}, resolve=True)
    if not isinstance(node, dict):
        raise EeslamInputError(None, "agent.train", "must be a mapping")
    extra = {k: node.pop(k) for k in ENV_NODES if k in node}
    knobs, algo_node = knobs_from({str(k): v for k, v in node.items()})
    return _env_cfg(cfg, extra), knobs, algo_node


def algorithm_builder(cfg: DictConfig) -> Any:
    """``cfg.agent.algorithm``'s build function (a dotted path); an import failure is an
    :class:`EeslamInputError` naming the key."""
    from hydra.utils import get_method

    try:
        return get_method(str(cfg.agent.algorithm))
    except Exception as exc:  # noqa: BLE001 - hydra wraps import errors in several types
        raise EeslamInputError(None, "agent.algorithm", f"cannot import: {exc}") from exc


def training_obs_config(cfg: DictConfig) -> Any:
    """The observation settings of ``cfg`` (``build_obs_config``), less the map when the agent's
    algorithm declares that it reads none: ``OBS_KEYS`` in the module of ``agent.algorithm``
    (D3QN: ``("scan",)``). The crop would be computed every step and never read; leaving it out
    changes no value the learner sees, and not the run's settings (its identity, its resume)."""
    from dataclasses import replace

    from eeslam.factory import build_obs_config

    obs_cfg = build_obs_config(cfg)
    keys = (getattr(inspect.getmodule(algorithm_builder(cfg)), "OBS_KEYS", None)
            if OmegaConf.select(cfg, "agent.algorithm") else None)
    if keys is not None and not {"map", "global_map"} & set(keys):
        obs_cfg = replace(obs_cfg, map_crop_cells=0, map_channels=(), global_cells=0)
    return obs_cfg


def build_envs(cfg: DictConfig, knobs: TrainKnobs) -> Any:
    """The ``num_envs`` batched training envs of ``cfg`` with the stop rules of ``knobs``."""
    from eeslam.env.vector import BatchActiveSlamEnv
    from eeslam.factory import (
        build_reward,
        build_sim_config,
        build_slam,
        build_world,
    )
    from eeslam.world.sampler import plan_sampler

    world = build_world(cfg.env)
    worlds = cfg.get("train_worlds")
    node = None if worlds is None else OmegaConf.to_container(worlds, resolve=True)
    if node is not None and not isinstance(node, dict):
        raise EeslamInputError(None, "agent.train.worlds", "must be a mapping or null")
    sampler = plan_sampler(None if node is None else {str(k): v for k, v in node.items()}, world)
    batch = BatchActiveSlamEnv(
        knobs.num_envs, world, build_sim_config(cfg), build_slam(cfg),
        build_reward(cfg), training_obs_config(cfg), max_episode_steps=knobs.max_episode_steps,
        map_done_threshold=knobs.map_done_threshold,
        random_start_clearance_m=knobs.random_start_clearance_m,
        plateau_steps=knobs.plateau_steps, plateau_min_gain=knobs.plateau_min_gain,
        world_sampler=sampler)
    goal = goal_config(cfg)
    if goal is None:
        return batch
    from eeslam.agents.goal.env import BatchGoalEnv

    return BatchGoalEnv(batch, goal)


def goal_config(cfg: DictConfig) -> Any:
    """The hierarchical variant's low level (``agent.goal``), or ``None`` for an agent whose
    action is the control command itself."""
    node = OmegaConf.select(cfg, "agent.goal")
    if node is None:
        return None
    from eeslam.agents.goal.driver import goal_config_of

    data = OmegaConf.to_container(node, resolve=True)
    if not isinstance(data, dict):
        raise EeslamInputError(None, "agent.goal", "must be a mapping or null")
    return goal_config_of({str(k): v for k, v in data.items()})


#: Env-1/2/3 and their earlier layouts (``env1_v1``, ``env1_v2``, ...): test worlds.
_TEST_WORLD = re.compile(r"env[123](_v\d+)?")


def build_eval_envs(cfg: DictConfig, knobs: TrainKnobs,
                    random_start_clearance_m: float | None = None) -> list[tuple[str, Any]]:
    """One env per validation world (never Env-1/2/3 or their earlier layouts: refused by
    name); with ``random_start_clearance_m`` each reset draws an explorable start pose that
    far from obstacles (from the reset seed) instead of the world's start."""
    from eeslam.env.active_slam_env import ActiveSlamEnv
    from eeslam.factory import (
        build_reward,
        build_sim_config,
        build_slam,
        build_world,
    )

    goal = goal_config(cfg)
    out = []
    for i, node in enumerate(knobs.validation):
        name = str(node.get("name", f"world{i}"))
        if any(_TEST_WORLD.fullmatch(str(n)) for n in (name, node.get("plan", ""))):
            raise EeslamInputError(None, f"agent.train.validation[{i}]",
                                   f"{name}: Env-1/2/3 are test worlds, not validation worlds")
        world = build_world(OmegaConf.create(node))
        env: Any = ActiveSlamEnv(
            world, build_sim_config(cfg), build_slam(cfg), build_reward(cfg),
            training_obs_config(cfg), max_episode_steps=knobs.eval_max_steps,
            map_done_threshold=knobs.eval_done_threshold, plateau_steps=knobs.plateau_steps,
            plateau_min_gain=knobs.plateau_min_gain,
            random_start_clearance_m=random_start_clearance_m)
        if goal is not None:
            from eeslam.agents.goal.env import GoalActiveSlamEnv

            env = GoalActiveSlamEnv(env, goal)
        out.append((name, env))
    return out


def device_of(knobs: TrainKnobs) -> torch.device:
    """``cuda`` when asked or (``auto``) available, else ``cpu``."""
    if knobs.device == "auto":
        return torch.device("cuda" if torch.cuda.is_available() else "cpu")
    return torch.device(knobs.device)


def train(cfg: DictConfig) -> dict[str, Any]:
    """Train ``cfg.agent`` with the shared harness; returns the summary dict."""
    torch.set_num_threads(1)
    ecfg, knobs, algo_node = split_train_config(cfg)
    overrides = _overrides()
    out_dir = run_dir_of(cfg)
    resuming = check_resume(cfg, out_dir, knobs)
    envs = build_envs(ecfg, knobs)            # all that can refuse the config comes first,
    eval_envs = build_eval_envs(ecfg, knobs)  # so a refused run leaves the folder as it was
    if knobs.collector == "worker":
        from eeslam.training.collector import WorkerEnvs

        envs = WorkerEnvs(envs)               # forked before torch builds the networks
    try:
        algo = algorithm_builder(cfg)(algo_node, knobs=knobs, envs=envs, seed=int(cfg.seed),
                                      device=device_of(knobs))
        out_dir.mkdir(parents=True, exist_ok=True)
        if not resuming:
            for stale in ("train_log.csv", "eval_log.csv", "policy_best.pt", "policy_last.pt"):
                (out_dir / stale).unlink(missing_ok=True)
            shutil.rmtree(out_dir / "tb", ignore_errors=True)
        atomic_write_text(out_dir / "config.yaml", OmegaConf.to_yaml(cfg, resolve=True))
        commits = record_provenance(out_dir, resuming, overrides)
        summary = train_run(envs, algo, knobs, out_dir, int(cfg.seed), eval_envs)
    finally:
        envs.close()
    plot_training_curves(out_dir / "train_log.csv", out_dir / "eval_log.csv",
                         out_dir / "training_curves.png", str(cfg.agent.get("method", "agent")),
                         knobs.collision_window)
    summary.update(agent=str(cfg.agent.name), env=str(cfg.env.name), seed=int(cfg.seed),
                   overrides=overrides, validation=[n for n, _ in eval_envs],
                   git_shas=commits)
    atomic_write_json(out_dir / "summary.json", summary)
    if knobs.ship_dir and summary["finished"]:
        dest = resolve_path(knobs.ship_dir, "agent.train.ship_dir")
        dest.mkdir(parents=True, exist_ok=True)
        for name in SHIPPED:
            shutil.copy2(out_dir / name, dest / name)
        log.info("shipped %s to %s", ", ".join(SHIPPED), dest)
    return summary


def _overrides() -> list[str]:
    try:
        from hydra.core.hydra_config import HydraConfig

        return [str(o) for o in HydraConfig.get().overrides.task]
    except (ImportError, ValueError):
        return []
