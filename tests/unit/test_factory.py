"""eeslam.factory: every group node is instantiated through compose(), meta keys dropped."""

from __future__ import annotations

from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from eeslam import factory
from eeslam.errors import EeslamInputError
from eeslam.world.base import World

ROOT = Path(__file__).resolve().parents[2]
CONF = ROOT / "eeslam" / "conf"
STANDINS = ROOT / "tests" / "integration"
SEARCH = f"hydra.searchpath=[file://{STANDINS / 'conf'}]"


def _compose(*overrides: str):
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        return compose("config", overrides=list(overrides))


@pytest.fixture()
def standins(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.syspath_prepend(str(STANDINS))


def test_node_kwargs_drops_meta_keys_and_resolves() -> None:
    node = OmegaConf.create({"_target_": "x.Y", "name": "n", "method": "M", "a": "${b}", "b": 2})
    assert factory.node_kwargs(node) == {"_target_": "x.Y", "a": 2, "b": 2}


def test_build_world_from_default_config() -> None:
    cfg = _compose()
    world = factory.build_world(cfg.env)
    assert isinstance(world, World)
    assert world.name == "env1"
    assert world.occupied.shape == world.spec.shape


def test_build_policy_drops_training_and_obs_nodes(standins: None) -> None:
    cfg = _compose(SEARCH, "agent=circle_fd", "env=tiny")
    assert "train" in cfg.agent and "obs" in cfg.agent  # would be refused as kwargs
    policy = factory.build_policy(cfg)
    assert type(policy).__name__ == "CirclePolicy"
    assert policy.stop_after == 40  # type: ignore[attr-defined]
    assert factory.method_name(cfg) == "FD"


def test_build_env_with_real_env_and_oracle_slam() -> None:
    cfg = _compose("agent=frontier", "slam=oracle", "max_steps=7", "map_done_threshold=0.5")
    env = factory.build_env(cfg)
    assert type(env).__name__ == "ActiveSlamEnv"
    assert env.world.name == "env1"
    assert env.max_episode_steps == 7
    assert env.map_done_threshold == 0.5
    assert type(env.slam).__name__ == "OracleSlam"


def test_build_env_uses_agent_obs_config(standins: None) -> None:
    cfg = _compose(SEARCH, "agent=circle_fd", "env=tiny", "slam=disc",
                   "env_class=standins.StandinEnv")
    env = factory.build_env(cfg)
    assert type(env).__name__ == "StandinEnv"
    assert factory.build_obs_config(cfg).crop_cells == 8


def test_reward_completeness_node() -> None:
    cfg = _compose()
    assert type(factory.build_reward(cfg)).__name__ == "CompletenessGainReward"


def test_bad_target_is_an_input_error() -> None:
    cfg = _compose("env._target_=eeslam.world.no_such_function")
    with pytest.raises(EeslamInputError) as err:
        factory.build_world(cfg.env)
    assert err.value.field == "env._target_"


def test_non_world_target_is_refused() -> None:
    node = OmegaConf.create({"_target_": "builtins.dict", "name": "x"})
    with pytest.raises(EeslamInputError, match="did not build a World"):
        factory.build_world(node)


def test_missing_mandatory_value_names_the_field() -> None:
    cfg = _compose("env=map")
    with pytest.raises(EeslamInputError) as err:
        factory.build_world(cfg.env)
    assert err.value.field == "env.path"
