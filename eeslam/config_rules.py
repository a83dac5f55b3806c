"""Ranges of the config groups' values, checked where a config enters (issue #20).

One table per group (``env``, ``sim``, ``slam``, ``agent``, ``agent.train``, ``reward``): a
dotted key, its type and its range (:class:`eeslam.run_settings.Rule`). A key that a config
does not have (another backend's option) is not checked; every number anywhere in the config
must be finite. :func:`check_groups` raises :class:`~eeslam.errors.EeslamInputError` naming the
key, the value and what is allowed, so ``eeslam-run`` / ``eeslam-train`` exit 2 with one line
before anything is built — ``slam.particles.n_particles=0`` never reaches NumPy, and a cell
size of 1e-6 m never asks for terabytes.

The ranges are wide: they refuse what cannot mean anything (a probability of 2, zero particles,
a negative step budget, a cell finer than 1 cm), not what is merely unusual. Memory that depends
on several values (a world's extent at its resolution, a log's extent at the map's) is capped by
:func:`check_grid_cells` with the readers' limits (:mod:`eeslam.world.fields`).
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping
from dataclasses import replace
from typing import Any

from omegaconf import DictConfig, ListConfig, OmegaConf

from eeslam.errors import EeslamInputError
from eeslam.run_settings import Rule, check_value
from eeslam.world.fields import (
    MAX_CELL_M,
    MAX_CELLS_PER_SIDE,
    MAX_CELLS_TOTAL,
    MIN_CELL_M,
    check_world_spec,
)

BIG = 1e9  # "any sensible count or length": the bound exists to refuse overflow, not taste


def _prob(key: str, closed: bool = False) -> Rule:
    """A probability: open (0, 1) for sensor models (logit of 0 or 1 is infinite)."""
    return Rule(key, "float", 0.0, 1.0, open_low=not closed, open_high=not closed)


def _pos(key: str, high: float = BIG) -> Rule:
    return Rule(key, "float", 0.0, high, open_low=True)


def _nonneg(key: str, high: float = BIG) -> Rule:
    return Rule(key, "float", 0.0, high)


def _count(key: str, low: int = 1, high: float = BIG, nullable: bool = False) -> Rule:
    return Rule(key, "int", low, high, nullable=nullable)


ENV_RULES: tuple[Rule, ...] = (
    Rule("env.resolution_m", "float", MIN_CELL_M, MAX_CELL_M),
    _nonneg("env.margin_m", 100.0),
    _nonneg("env.start_clearance_m", 10.0),
    _count("env.seed", 0, 2**63 - 1),
    _count("env.occupied_min_value", 1, 100),
    _pos("env.calibration.mc_view_range_m", 100.0),
    Rule("env.calibration.mc_target_coverage", "float", 0.0, 1.0, open_low=True),
    Rule("env.calibration.mc_return_to_start", "bool"),
)

SIM_RULES: tuple[Rule, ...] = (
    _pos("sim.v_max_m_s", 10.0), _pos("sim.w_max_rad_s", 100.0), _pos("sim.dt_s", 10.0),
    _pos("sim.robot_radius_m", 10.0), _count("sim.n_beams", 1, 100_000),
    _nonneg("sim.range_min_m", 1000.0), _pos("sim.range_max_m", 1000.0),
    _nonneg("sim.range_noise_std_m", 10.0), _nonneg("sim.collision_min_range_m", 10.0),
    *(_nonneg(f"sim.odom_alpha{i}", 10.0) for i in range(1, 5)),
)

SLAM_RULES: tuple[Rule, ...] = (
    # rbpf (sections, eeslam/slam/rbpf_options.py)
    _count("slam.particles.n_particles", 1, 10_000),
    _prob("slam.particles.resample_threshold", closed=True),
    _prob("slam.map.hit_probability"), _prob("slam.map.miss_probability"),
    _prob("slam.map.min_probability"), _prob("slam.map.max_probability"),
    _count("slam.map.tile_cells", 1, 4096),
    _prob("slam.map.occupied_threshold", closed=True),
    _prob("slam.map.free_threshold", closed=True),
    _count("slam.likelihood.kernel_cells", 0, 100),
    _pos("slam.likelihood.sigma_score_m", 100.0),
    _pos("slam.likelihood.sigma_likelihood_m", 100.0),
    _pos("slam.likelihood.obs_sigma_gain", BIG),
    _pos("slam.scan_matcher.step_m", 100.0), _pos("slam.scan_matcher.step_deg", 360.0),
    _count("slam.scan_matcher.refinements", 0, 1000),
    _prob("slam.scan_matcher.min_score_fraction", closed=True),
    _nonneg("slam.search_window.linear_window_m", 100.0),
    _nonneg("slam.search_window.max_linear_window_m", 100.0),
    _nonneg("slam.search_window.angular_window_deg", 360.0),
    _nonneg("slam.search_window.max_angular_window_deg", 360.0),
    _pos("slam.search_window.linear_step_m", 100.0),
    _pos("slam.search_window.angular_step_deg", 360.0),
    _nonneg("slam.update.linear_update_m"), _nonneg("slam.update.angular_update_deg", 360.0),
    Rule("slam.update.temporal_update_s", "float", -BIG, BIG),
    # graph (sections)
    _pos("slam.range.max_range_m", 1000.0), _nonneg("slam.range.missing_ray_length_m", 1000.0),
    _nonneg("slam.range.voxel_filter_m", 10.0),
    Rule("slam.submaps.resolution_m", "float", MIN_CELL_M, MAX_CELL_M),
    _count("slam.submaps.scans_per_submap", 1, 1_000_000),
    _prob("slam.submaps.hit_probability"), _prob("slam.submaps.miss_probability"),
    _prob("slam.submaps.min_probability"), _prob("slam.submaps.max_probability"),
    _count("slam.real_time_csm.levels", 1, 16), _count("slam.loop_search.levels", 1, 16),
    _nonneg("slam.real_time_csm.linear_search_window_m", 100.0),
    _nonneg("slam.real_time_csm.rotation_sigma_per_rad", 100.0),
    _nonneg("slam.real_time_csm.rotation_sigma_per_m", 100.0),
    _pos("slam.real_time_csm.min_rotation_sigma_deg", 360.0),
    _nonneg("slam.real_time_csm.rotation_sigma_scale", 1e6),
    _nonneg("slam.loop_search.linear_search_window_m", 1000.0),
    _count("slam.refinement.iterations", 0, 10_000),
    _prob("slam.loop_search.sampling_ratio", closed=True),
    _prob("slam.global_search.sampling_ratio", closed=True),
    _count("slam.solver.optimise_every_n_nodes", 0, 10_000_000),
    _prob("slam.output.occupied_threshold", closed=True),
    _prob("slam.output.free_threshold", closed=True),
    # oracle
    _prob("slam.mapping.p_hit"), _prob("slam.mapping.p_miss"),
    _prob("slam.mapping.occupied_thresh", closed=True),
    _prob("slam.mapping.free_thresh", closed=True),
    Rule("slam.mapping.no_return_range_m", "float", 0.0, 1000.0, nullable=True, open_low=True),
    _nonneg("slam.pose_std_m", 100.0), _nonneg("slam.yaw_std_rad", 100.0),
)

#: ``agent.train`` (:class:`eeslam.training.knobs.TrainKnobs`); keys relative to the node.
TRAIN_RULES: tuple[Rule, ...] = (
    _count("total_env_steps", 1, 10**12), _count("num_envs", 1, 1024),
    _nonneg("updates_per_env_step", 1000.0), _count("learning_starts", 0, 10**12),
    _count("checkpoint_every_steps", 1, 10**12), _count("eval_every_steps", 0, 10**12),
    Rule("wall_time_s", "float", 0.0, BIG, nullable=True, open_low=True),
    _count("collision_window", 1, 10**9), _count("max_episode_steps", 1, 10**9),
    Rule("random_start_clearance_m", "float", 0.0, 10.0, nullable=True),
    Rule("map_done_threshold", "float", 0.0, 1.0, nullable=True, open_low=True),
    _count("plateau_steps", 1, 10**9, nullable=True), _nonneg("plateau_min_gain", 1.0),
    _count("log_every_updates", 1, 10**12), Rule("progress", "bool"), Rule("resume", "bool"),
    _count("eval_max_steps", 1, 10**9),
    Rule("eval_done_threshold", "float", 0.0, 1.0, open_low=True),
    _nonneg("eval_collision_penalty", 1000.0), _count("buffer_size", 1, 10**10),
)

AGENT_RULES: tuple[Rule, ...] = (
    *(replace(r, key="agent.train." + r.key) for r in TRAIN_RULES),
    Rule("agent.explore_threshold", "float", 0.0, 1.0, open_low=True),
    Rule("agent.exploit_done_threshold", "float", 0.0, 1.0, open_low=True),
    _count("agent.exploit_max_steps", 0, 10**9), _prob("agent.epsilon", closed=True),
    Rule("agent.done_threshold", "float", 0.0, 1.0, nullable=True, open_low=True),
    _count("agent.plateau_steps", 1, 10**9, nullable=True),
    _pos("agent.speed_m_s", 10.0), _count("agent.n_laps", 1, 1000),
    _pos("agent.planner_frequency_hz", 1000.0), _nonneg("agent.progress_timeout_s"),
    _count("agent.obs.n_scan", 1, 100_000), _count("agent.obs.map_crop_cells", 0, 4096),
    _pos("agent.obs.map_crop_resolution_m", 100.0),
    _prob("agent.obs.unknown_value", closed=True),
    Rule("agent.obs.too_close", "str", choices=("open", "blocked")),
    _count("agent.obs.global_cells", 0, 1024),
    Rule("agent.obs.phase_threshold", "float", 0.0, 1.0, open_low=True),
    _nonneg("agent.localiser.prior_cost_m2", 1.0),
    Rule("agent.coverage.view_range_m", "float", 0.0, 100.0, open_low=True, nullable=True),
    Rule("agent.coverage.target_coverage", "float", 0.0, 1.0, open_low=True, nullable=True),
    Rule("agent.coverage.return_to_start", "bool", nullable=True),
    _prob("agent.train.worlds.fixed_share", closed=True),
    _count("agent.train.ddpg.batch_size", 1, 10**7), _count("agent.train.d3qn.batch_size", 1,
                                                             10**7),
    _prob("agent.train.ddpg.gamma", closed=True), _prob("agent.train.d3qn.gamma", closed=True),
    _prob("agent.train.ddpg.tau", closed=True), _pos("agent.train.ddpg.actor_lr", 10.0),
    _pos("agent.train.ddpg.critic_lr", 10.0), _pos("agent.train.d3qn.learning_rate", 10.0),
)

REWARD_RULES: tuple[Rule, ...] = (
    Rule("reward.map_done_threshold", "float", 0.0, 1.0, open_low=True),
    Rule("reward.explore_threshold", "float", 0.0, 1.0, open_low=True),
    _prob("reward.tau"), _prob("reward.rho"), _nonneg("reward.dis_min_m", 100.0),
    _count("reward.exclude_recent_steps", 0, 10**9), _pos("reward.w_max_rad_s", 100.0),
    _count("reward.tolerance_beams", 0, 100_000), _pos("reward.eta", BIG),
    Rule("reward.too_close", "str", choices=("open", "blocked")),
)

GROUP_RULES: tuple[Rule, ...] = ENV_RULES + SIM_RULES + SLAM_RULES + AGENT_RULES + REWARD_RULES

_ABSENT = object()


def _leaves(node: Any, prefix: str) -> Iterator[tuple[str, Any]]:
    """``(dotted key, value)`` of every leaf (interpolations resolved, ``???`` skipped)."""
    if isinstance(node, DictConfig):
        for k in node.keys():
            if OmegaConf.is_missing(node, k):
                continue
            yield from _leaves(node[k], f"{prefix}.{k!s}" if prefix else str(k))
    elif isinstance(node, ListConfig):
        for i in range(len(node)):
            yield from _leaves(node[i], f"{prefix}[{i}]")
    elif isinstance(node, Mapping):
        for k, v in node.items():
            yield from _leaves(v, f"{prefix}.{k}" if prefix else str(k))
    elif isinstance(node, list | tuple):
        for i, v in enumerate(node):
            yield from _leaves(v, f"{prefix}[{i}]")
    else:
        yield prefix, node


def check_finite(cfg: Any, skip: tuple[str, ...] = ("hydra",)) -> None:
    """Refuse a NaN or infinite number anywhere in ``cfg`` (``slam.sigma_score_m=nan``)."""
    for top in list(cfg.keys()):
        if str(top) in skip or (isinstance(cfg, DictConfig) and OmegaConf.is_missing(cfg, top)):
            continue
        for key, value in _leaves(cfg[top], str(top)):
            if isinstance(value, float) and not math.isfinite(value):
                raise EeslamInputError(None, key, f"got {value!r}; allowed: a finite number")


def _select(cfg: Any, key: str) -> Any:
    if isinstance(cfg, DictConfig):
        return OmegaConf.select(cfg, key, default=_ABSENT, throw_on_missing=False)
    node: Any = cfg
    for part in key.split("."):
        if not isinstance(node, Mapping) or part not in node:
            return _ABSENT
        node = node[part]
    return node


def check_rules(cfg: Any, rules: tuple[Rule, ...], prefix: str = "") -> None:
    """Check every key of ``rules`` that ``cfg`` holds; ``prefix`` names the node in errors."""
    for rule in rules:
        value = _select(cfg, rule.key)
        if value is _ABSENT or value == "???":
            continue
        named = replace(rule, key=prefix + rule.key) if prefix else rule
        check_value(named, value)


def check_groups(cfg: Any) -> None:
    """Finiteness everywhere, then :data:`GROUP_RULES`, of a composed config."""
    try:
        check_finite(cfg)
        check_rules(cfg, GROUP_RULES)
    except EeslamInputError:
        raise
    except Exception as exc:  # an interpolation that does not resolve
        raise EeslamInputError(None, "config", " ".join(str(exc).split())[:200]) from None


def check_grid_cells(nx: float, ny: float, what: str, path: str | None = None) -> None:
    """Refuse a grid larger than the readers' limits (:data:`MAX_CELLS_PER_SIDE` per side,
    :data:`MAX_CELLS_TOTAL` in all), before anything is allocated."""
    if not (math.isfinite(nx) and math.isfinite(ny)) or max(nx, ny) > MAX_CELLS_PER_SIDE \
            or nx * ny > MAX_CELLS_TOTAL:
        raise EeslamInputError(path, what, f"{nx:.4g} x {ny:.4g} cells exceeds the limit of "
                               f"{MAX_CELLS_PER_SIDE} per side and {MAX_CELLS_TOTAL} in all")


def check_world(world: Any) -> None:
    """Refuse a world no run can mean anything in (:func:`eeslam.world.fields.check_world_spec`:
    a 1 x 1 map, a 1e6 m cell) or one without reachable free area."""
    path = world.source or world.name
    check_world_spec(world.spec, path)
    area = float(world.area_m2)
    if not (math.isfinite(area) and area > 0.0):
        raise EeslamInputError(path, "area_m2", f"got {area:g}; the world has no reachable "
                               "free space")
