"""``train(cfg)``: the DDPG + BEE training run behind ``eeslam-train agent=ddpg_bee env=env2``.

Builds ``train.num_envs`` copies of the Active SLAM env of ``cfg`` (world, simulator, SLAM,
reward) as one :class:`~eeslam.env.vector.BatchActiveSlamEnv`, runs
:func:`~eeslam.agents.loop.train_loop` in the run folder (``cfg.run_dir``, else Hydra's output
dir ``results/train/<agent>/seed=<k>``), draws the collision-rate curve and, when
``train.ship_dir`` is set, copies ``policy.pt``, ``config.yaml``, ``train_log.csv``,
``collision_rate.png`` and ``summary.json`` there (``results/checkpoints/ddpg_bee``).
"""

from __future__ import annotations

import json
import logging
import shutil
from pathlib import Path
from typing import Any

import torch
from omegaconf import DictConfig, OmegaConf

from eeslam.agents.ddpg import TABLE2, DdpgConfig, config_from_dict, config_to_dict
from eeslam.agents.loop import TrainConfig, train_loop
from eeslam.agents.plots import plot_collision_rate
from eeslam.errors import EeslamInputError

log = logging.getLogger(__name__)

#: ``train:`` keys that configure the run around the loop, not :class:`TrainConfig`.
OUTER_KEYS = ("ddpg", "max_episode_steps", "map_done_threshold", "random_start_clearance_m",
              "resume", "ship_dir", "preset")
#: ``train.preset`` values: ``null`` (the ``train.ddpg`` node as written) or ``table2``.
PRESETS = {"table2": TABLE2}
SHIPPED = ("policy.pt", "config.yaml", "train_log.csv", "collision_rate.png", "summary.json")


def run_dir_of(cfg: DictConfig) -> Path:
    """``cfg.run_dir`` if set, else Hydra's output dir, else ``results/train/<name>/seed=<k>``."""
    if cfg.get("run_dir"):
        return Path(str(cfg.run_dir))
    try:
        from hydra.core.hydra_config import HydraConfig

        return Path(HydraConfig.get().runtime.output_dir)
    except (ImportError, ValueError):
        return Path("results") / "train" / str(cfg.agent.name) / f"seed={int(cfg.seed)}"


def configs_of(cfg: DictConfig) -> tuple[DdpgConfig, TrainConfig, dict[str, Any]]:
    """Split ``cfg.agent.train`` into DDPG hyperparameters, loop settings and outer settings."""
    node = cfg.agent.get("train")
    raw = OmegaConf.to_container(node, resolve=True) if node is not None else {}
    if not isinstance(raw, dict):
        raise EeslamInputError(None, "agent.train", "must be a mapping")
    outer = {k: raw.pop(k) for k in OUTER_KEYS if k in raw}
    ddpg = dict(outer.get("ddpg") or {})
    preset = outer.get("preset")
    if preset:
        if preset not in PRESETS:
            raise EeslamInputError(None, "agent.train.preset",
                                   f"unknown preset {preset!r}; known: {sorted(PRESETS)}")
        ddpg.update(PRESETS[str(preset)])
        outer["ddpg"] = ddpg
    try:
        dcfg = config_from_dict(ddpg)
    except (TypeError, ValueError) as exc:
        raise EeslamInputError(None, "agent.train.ddpg", str(exc)) from exc
    try:
        tcfg = TrainConfig(**{str(k): v for k, v in raw.items()}, seed=int(cfg.seed))
    except TypeError as exc:
        raise EeslamInputError(None, "agent.train", str(exc)) from exc
    return dcfg, tcfg, outer


def build_train_envs(cfg: DictConfig, num_envs: int, max_episode_steps: int,
                     map_done_threshold: float | None,
                     random_start_clearance_m: float | None = None) -> Any:
    """The batched training environments of ``cfg`` (each copy owns its SLAM and reward);
    ``random_start_clearance_m`` set: every episode starts at a random explorable pose."""
    from eeslam.env.vector import BatchActiveSlamEnv
    from eeslam.factory import (
        build_obs_config,
        build_reward,
        build_sim_config,
        build_slam,
        build_world,
    )

    return BatchActiveSlamEnv(
        num_envs, build_world(cfg.env), build_sim_config(cfg), build_slam(cfg),
        build_reward(cfg), build_obs_config(cfg), max_episode_steps=max_episode_steps,
        map_done_threshold=map_done_threshold, random_start_clearance_m=random_start_clearance_m,
    )


def _check_obs(dcfg: DdpgConfig, obs_cfg: Any) -> None:
    if int(obs_cfg.n_scan) != dcfg.net.n_scan:
        raise EeslamInputError(None, "agent.obs.n_scan",
                               f"{obs_cfg.n_scan} != network n_scan {dcfg.net.n_scan}")
    if int(obs_cfg.map_crop_cells) != dcfg.net.map_cells:
        raise EeslamInputError(None, "agent.obs.map_crop_cells", f"{obs_cfg.map_crop_cells} "
                               f"!= network map_cells {dcfg.net.map_cells}")


def train(cfg: DictConfig) -> dict[str, Any]:
    """Train the paper's agent on ``cfg.env`` (Env-2 by default); returns a summary dict."""
    torch.set_num_threads(1)
    dcfg, tcfg, outer = configs_of(cfg)
    out_dir = run_dir_of(cfg)
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / "config.yaml").write_text(OmegaConf.to_yaml(cfg, resolve=True))
    envs = build_train_envs(cfg, tcfg.num_envs, int(outer.get("max_episode_steps", 1000)),
                            outer.get("map_done_threshold"), outer.get("random_start_clearance_m"))
    _check_obs(dcfg, envs.envs[0].obs_cfg if hasattr(envs, "envs") else _obs_default())
    summary = train_loop(envs, dcfg, tcfg, out_dir, resume=bool(outer.get("resume", True)))
    plot_collision_rate(out_dir / "train_log.csv", out_dir / "collision_rate.png",
                        tcfg.collision_window)
    for key in ("out_dir", "policy", "log_csv"):
        summary[key] = _repo_relative(Path(str(summary[key])))
    summary.update(overrides=_overrides(), env=str(cfg.env.name), seed=int(cfg.seed),
                   preset=outer.get("preset"), ddpg=config_to_dict(dcfg),
                   deviations_from_table2=table2_deviations(dcfg),
                   num_envs=tcfg.num_envs,
                   updates_per_step=tcfg.updates_per_step, paper_total_env_steps=6_000_000,
                   paper_episodes_to_collision_rate_0_2=3600)
    (out_dir / "summary.json").write_text(json.dumps(summary, indent=2, default=str))
    ship = outer.get("ship_dir")
    if ship:
        dest = Path(str(ship))
        dest.mkdir(parents=True, exist_ok=True)
        for name in SHIPPED:
            shutil.copy2(out_dir / name, dest / name)
        log.info("shipped %s to %s", ", ".join(SHIPPED), dest)
    log.info("training summary: %s", summary)
    return summary


def table2_deviations(dcfg: DdpgConfig) -> dict[str, dict[str, float]]:
    """The DDPG values of ``dcfg`` that differ from Table 2: ``{key: {"used", "table2"}}``."""
    used = {k: float(getattr(dcfg, k)) for k in TABLE2}
    return {k: {"used": used[k], "table2": float(v)} for k, v in TABLE2.items()
            if used[k] != float(v)}


def _repo_relative(path: Path) -> str:
    """``path`` relative to the repository root when it lies inside it (no absolute paths in the
    shipped summary), else as given."""
    root = Path(__file__).resolve().parents[2]
    try:
        return str(path.resolve().relative_to(root))
    except ValueError:
        return str(path)


def _overrides() -> list[str]:
    """The command-line overrides of this ``eeslam-train`` call (empty outside Hydra)."""
    try:
        from hydra.core.hydra_config import HydraConfig

        return [str(o) for o in HydraConfig.get().overrides.task]
    except (ImportError, ValueError):
        return []


def _obs_default() -> Any:
    from eeslam.env.observation import ObsConfig

    return ObsConfig()
