"""Table 2 preset, the head pre-activation penalty and the shipped reward scale (issue #6 fixes)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import torch
from hydra import compose, initialize_config_dir

from eeslam.agents.ddpg import TABLE2, Ddpg, DdpgConfig
from eeslam.agents.ddpg_algorithm import ALGO_KEYS, ddpg_config_of, table2_deviations
from eeslam.agents.networks import Actor, NetConfig
from eeslam.agents.replay import ReplayBuffer
from eeslam.errors import EeslamInputError

torch.set_num_threads(1)
CONF = Path(__file__).resolve().parents[2] / "eeslam" / "conf"
SMALL = NetConfig(hidden=32, map_features=16, conv_channels=(4, 8))
SHAPES = {"scan": (180,), "prev_action": (2,), "map": (1, 16, 16)}


def _cfg(*overrides: str):
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        return compose("train", overrides=list(overrides))


def configs_of(cfg):  # type: ignore[no-untyped-def]
    """The DDPG config and algorithm node the harness gives ``ddpg_algorithm.build``."""
    from omegaconf import OmegaConf

    node = OmegaConf.to_container(cfg.agent.train, resolve=True)
    algo = {k: v for k, v in node.items() if k in ALGO_KEYS}
    return ddpg_config_of(algo), None, algo


def test_shipped_ddpg_deviates_and_table2_preset_restores_the_paper() -> None:
    shipped, _, _ = configs_of(_cfg())
    assert (shipped.tau, shipped.actor_lr, shipped.critic_lr, shipped.critic_l2) == (
        0.005, 1e-4, 1e-3, 0.0)
    paper, _, outer = configs_of(_cfg("agent.train.preset=table2"))
    assert (paper.tau, paper.actor_lr, paper.critic_lr, paper.critic_l2) == (1e-3, 1e-3, 1e-4, 1e-2)
    assert paper.actor_preact_l2 == 0.0 and paper.batch_size == 64
    assert outer["preset"] == "table2" and TABLE2["tau"] == paper.tau
    assert table2_deviations(paper) == {}
    assert table2_deviations(shipped)["tau"] == {"used": 0.005, "table2": 0.001}
    assert set(table2_deviations(shipped)) == {"actor_lr", "critic_lr", "critic_l2", "tau",
                                               "actor_preact_l2", "twin_critic", "policy_delay",
                                               "target_noise_std"}
    assert (paper.twin_critic, paper.policy_delay, paper.target_noise_std) == (False, 1, 0.0)
    with pytest.raises(EeslamInputError, match="preset"):
        configs_of(_cfg("agent.train.preset=bogus"))


def test_actor_squash_of_preactivations_is_forward() -> None:
    torch.manual_seed(0)
    actor = Actor(SMALL)
    rng = np.random.default_rng(0)
    obs = {"scan": torch.rand(5, 180), "prev_action": torch.rand(5, 2),
           "map": torch.from_numpy(rng.random((5, 1, 16, 16), dtype=np.float32))}
    z = actor.preactivations(obs)
    assert torch.allclose(actor.squash(z), actor(obs))
    assert torch.allclose(actor.squash(torch.tensor([[0.0, 0.0]])), torch.tensor([[0.5, 0.0]]))


def test_preactivation_penalty_pulls_saturated_head_back() -> None:
    """A v head driven deep into sigmoid saturation (v ≈ 0) gets no gradient from Q; the
    penalty alone moves z_v back towards 0 (critic lr 0 keeps Q fixed)."""
    rng = np.random.default_rng(2)
    o = {"scan": rng.random((64, 180)), "prev_action": rng.random((64, 2)),
         "map": rng.random((64, 1, 16, 16))}
    rb = ReplayBuffer(64, SHAPES)
    rb.add(o, o, rng.uniform(0, 1, (64, 2)), np.zeros(64), np.zeros(64, bool))
    batch = rb.sample(64, rng)
    zs = []
    for lam in (0.0, 1.0):
        agent = Ddpg(DdpgConfig(net=SMALL, critic_lr=0.0, actor_lr=1e-2, actor_preact_l2=lam),
                     seed=0)
        with torch.no_grad():
            agent.actor.head.bias[0] = -12.0           # v = sigmoid(-12) ≈ 6e-6
        for _ in range(30):
            agent.update(batch)
        with torch.no_grad():
            zs.append(float(agent.actor.preactivations(batch["obs"])[:, 0].mean()))
    assert zs[0] < -11.0                                # plain DDPG: stuck at v ≈ 0
    assert zs[1] > zs[0] + 0.2                          # penalty: moving out of saturation


def test_shipped_reward_scale_keeps_crash_comparable_to_a_horizon_of_mapping() -> None:
    r = _cfg().reward
    crash, done = float(r.alpha) * float(r.r_crash), float(r.alpha) * float(r.r_mapdone)
    assert crash == pytest.approx(-10.0) and done == pytest.approx(10.0)
