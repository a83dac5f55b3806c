"""MC's per-world coverage calibration: ``env.calibration`` travels with the world and sets MC's
coverage values left null (issue #18); MC stays one table row across worlds."""

from __future__ import annotations

import numpy as np
import pytest
from hydra import compose, initialize_config_dir

from baselines.mc.coverage import CoverageConfig
from baselines.mc.policy import ManualControlPolicy
from eeslam.config_rules import check_groups
from eeslam.env.named import build_named
from eeslam.errors import EeslamInputError
from eeslam.factory import build_policy, build_world
from eeslam.paths import REPO_ROOT
from eeslam.types import GridSpec, Pose2D
from eeslam.world.base import World

CONF = REPO_ROOT / "eeslam" / "conf"


def _cfg(*overrides: str):  # type: ignore[no-untyped-def]
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        return compose("config", overrides=["method=MC", *overrides])


def _planned(*overrides: str) -> ManualControlPolicy:
    cfg = _cfg(*overrides)
    policy = build_policy(cfg)
    assert isinstance(policy, ManualControlPolicy)
    policy.reset(build_world(cfg.env), np.random.default_rng(0))
    return policy


@pytest.mark.parametrize("env", ["env1", "env2", "env3"])
def test_a_paper_world_sets_mc_coverage_and_still_builds(env: str) -> None:
    cfg = _cfg(f"env={env}")
    world = build_world(cfg.env)  # the calibration block is no builder argument ...
    assert world.name == env and dict(world.calibration) == dict(cfg.env.calibration)
    assert build_named("world", env).calibration == world.calibration  # gymnasium.make too
    policy = _planned(f"env={env}")
    assert policy.coverage_cfg.view_range_m == cfg.env.calibration.mc_view_range_m
    assert policy.coverage_cfg.target_coverage == cfg.env.calibration.mc_target_coverage
    closed = cfg.env.calibration.get("mc_return_to_start", True)
    assert policy.coverage_cfg.return_to_start == closed


def _ends_at_start(policy: ManualControlPolicy) -> bool:
    return bool(np.hypot(*(policy.route_xy_m[-1] - policy.route_xy_m[0])) < 0.1)


def test_env1s_lap_is_open_unless_the_command_line_closes_it() -> None:
    """Env-1 v3 is a serpentine without a loop: its calibration makes MC's one lap open."""
    env1 = _planned("env=env1")
    assert not env1.coverage_cfg.return_to_start
    assert not _ends_at_start(env1)
    assert _ends_at_start(_planned("env=env1", "agent.coverage.return_to_start=true"))
    assert _ends_at_start(_planned("env=env2"))                 # no such key: closed, the default
    with pytest.raises(EeslamInputError) as err:               # a second lap needs a closed one
        _planned("env=env1", "agent.n_laps=2")
    assert err.value.field == "agent.coverage.return_to_start"


def test_mc_is_one_table_row_across_the_calibrated_worlds() -> None:
    from omegaconf import OmegaConf

    from eeslam.identity import row_settings, settings_key, settings_of

    keys = {settings_key(row_settings(settings_of(OmegaConf.to_container(
        _cfg(f"env={env}", f"seed={seed}"), resolve=True))))
        for env, seed in (("env1", 0), ("env2", 1), ("env3", 2))}
    assert len(keys) == 1


def test_worlds_without_calibration_keep_the_defaults_and_the_command_line_wins() -> None:
    default = CoverageConfig()
    plain = _planned("env=generated")
    assert plain.coverage_cfg.view_range_m == default.view_range_m
    assert plain.coverage_cfg.target_coverage == default.target_coverage
    pinned = _planned("env=env3", "agent.coverage.view_range_m=3.0")
    assert pinned.coverage_cfg.view_range_m == 3.0
    assert pinned.coverage_cfg.target_coverage == 0.997      # the world's, not pinned


def _hall() -> World:
    """An empty 6 x 2 m hall, start at its west end."""
    spec = GridSpec(0.05, 0.0, 0.0, 124, 44)
    occ = np.zeros(spec.shape, dtype=bool)
    occ[:2, :] = occ[-2:, :] = occ[:, :2] = occ[:, -2:] = True
    return World("hall", spec, occ, Pose2D(0.5, 1.1, 0.0), 12.0, None, "test:hall")


def _lap_m(**coverage: float) -> float:
    mc = ManualControlPolicy(coverage=coverage)
    mc.reset(_hall(), np.random.default_rng(0))
    return float(np.hypot(*np.diff(mc.route_xy_m, axis=0).T).sum())


def test_the_route_length_follows_the_calibration_values() -> None:
    # a shorter view range needs more viewpoints: a longer lap (Env-3's calibration)
    assert _lap_m(view_range_m=1.0) > _lap_m(view_range_m=2.0) > _lap_m(view_range_m=3.5)
    # a lower coverage target leaves the costliest corners out: a shorter lap (Env-2's)
    assert _lap_m(view_range_m=1.0, target_coverage=0.9) < _lap_m(view_range_m=1.0)


@pytest.mark.parametrize("override,key", [
    ("env.calibration.mc_target_coverage=1.5", "env.calibration.mc_target_coverage"),
    ("env.calibration.mc_view_range_m=0", "env.calibration.mc_view_range_m"),
    ("agent.coverage.view_range_m=-1", "agent.coverage.view_range_m"),
    ("agent.coverage.target_coverage=0", "agent.coverage.target_coverage"),
    ("+env.calibration.mc_return_to_start=maybe", "env.calibration.mc_return_to_start"),
    ("agent.coverage.return_to_start=2", "agent.coverage.return_to_start"),
])
def test_calibration_values_out_of_range_are_refused(override: str, key: str) -> None:
    with pytest.raises(EeslamInputError) as err:
        check_groups(_cfg("env=env2", override))
    assert err.value.field == key
