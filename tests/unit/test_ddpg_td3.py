"""TD3's three switches on the DDPG learner: clipped double-Q, delayed actor, target smoothing."""

from __future__ import annotations

import copy

import numpy as np
import pytest
import torch
import torch.nn.functional as F

from eeslam.agents.ddpg import Ddpg, DdpgConfig, td_target
from eeslam.agents.networks import Critic, NetConfig

torch.set_num_threads(1)
SMALL = NetConfig(hidden=32, map_features=16, conv_channels=(4, 8))
TD3 = dict(twin_critic=True, policy_delay=2, target_noise_std=0.2, target_noise_clip=0.5)


def _batch(b: int = 16, seed: int = 0) -> dict:
    g = torch.Generator().manual_seed(seed)
    obs = lambda: {"scan": torch.rand(b, 180, generator=g),  # noqa: E731
                   "prev_action": torch.rand(b, 2, generator=g),
                   "map": torch.rand(b, 1, 16, 16, generator=g)}
    return {"obs": obs(), "next_obs": obs(), "actions": torch.rand(b, 2, generator=g),
            "rewards": torch.randn(b, generator=g), "terminated": torch.zeros(b)}


def test_twin_critic_shares_the_encoder_and_target_takes_the_minimum() -> None:
    agent = Ddpg(DdpgConfig(net=SMALL, twin_critic=True), seed=0)
    critic = agent.critic_target
    assert len(critic.bodies) == 2 and len(critic.heads) == 2
    assert sum(1 for n, _ in critic.named_parameters() if n.startswith("encoder")) == len(
        list(critic.encoder.parameters()))
    nxt = _batch()["next_obs"]
    with torch.no_grad():
        torch.nn.init.constant_(critic.heads[1].bias, 5.0)   # Q2 far above Q1
        a = agent.actor_target(nxt)
        q1, q2 = critic.all_q(critic.encoder(nxt), a)
        assert torch.equal(agent.target_q(nxt), torch.minimum(q1, q2))
        assert torch.equal(agent.target_q(nxt), q1)
        torch.nn.init.constant_(critic.heads[1].bias, -5.0)  # now Q2 is the smaller
        q2 = critic.all_q(critic.encoder(nxt), a)[1]
        assert torch.equal(agent.target_q(nxt), q2)
    single = Critic(SMALL)
    assert len(single.heads) == 1


def test_critic_loss_sums_both_heads_against_one_target() -> None:
    agent = Ddpg(DdpgConfig(net=SMALL, twin_critic=True, critic_lr=0.0, actor_lr=0.0), seed=1)
    b = _batch(seed=1)
    y = td_target(b["rewards"], b["terminated"], agent.target_q(b["next_obs"]), agent.cfg.gamma)
    with torch.no_grad():
        q1, q2 = agent.critic.all_q(agent.critic.encoder(b["obs"]), b["actions"])
    expected = float(F.mse_loss(q1, y) + F.mse_loss(q2, y))
    assert agent.update(b)["losses/critic"] == pytest.approx(expected, rel=1e-5)


def test_policy_delay_moves_actor_and_targets_every_kth_update_only() -> None:
    agent = Ddpg(DdpgConfig(net=SMALL, **TD3), seed=2)
    b = _batch(seed=2)
    actor0 = copy.deepcopy(agent.actor.state_dict())
    tgt0 = copy.deepcopy(agent.critic_target.state_dict())
    critic0 = copy.deepcopy(agent.critic.state_dict())
    out = agent.update(b)                                   # update 1: critic only
    assert "losses/actor" not in out
    assert all(torch.equal(v, agent.actor.state_dict()[k]) for k, v in actor0.items())
    assert all(torch.equal(v, agent.critic_target.state_dict()[k]) for k, v in tgt0.items())
    assert any(not torch.equal(v, agent.critic.state_dict()[k]) for k, v in critic0.items())
    out = agent.update(b)                                   # update 2: actor and targets too
    assert "losses/actor" in out
    assert any(not torch.equal(v, agent.actor.state_dict()[k]) for k, v in actor0.items())
    assert any(not torch.equal(v, agent.critic_target.state_dict()[k]) for k, v in tgt0.items())
    with pytest.raises(ValueError, match="policy_delay"):
        Ddpg(DdpgConfig(net=SMALL, policy_delay=0))


def test_target_smoothing_noise_is_clipped_bounded_and_seeded() -> None:
    cfg = DdpgConfig(net=SMALL, twin_critic=True, target_noise_std=10.0, target_noise_clip=0.3)
    nxt = _batch(b=256, seed=3)["next_obs"]
    agent = Ddpg(cfg, seed=3)
    seen: list[torch.Tensor] = []
    real_all_q = agent.critic_target.all_q

    def spy(features: torch.Tensor, action: torch.Tensor) -> list[torch.Tensor]:
        seen.append(action.clone())
        return real_all_q(features, action)

    agent.critic_target.all_q = spy  # type: ignore[method-assign]
    agent.target_q(nxt)
    with torch.no_grad():
        clean = agent.actor_target(nxt)
    a = seen[0]
    assert float((a - clean).abs().max()) <= 0.3 + 1e-6            # clipped noise
    assert float((a - clean).abs().max()) > 0.29                    # std 10: the clip binds
    assert float(a[:, 0].min()) >= 0.0 and float(a[:, 0].max()) <= 1.0
    assert float(a[:, 1].min()) >= -1.0 and float(a[:, 1].max()) <= 1.0
    assert torch.equal(Ddpg(cfg, seed=3).target_q(nxt), Ddpg(cfg, seed=3).target_q(nxt))


def test_td3_state_dict_resumes_bit_for_bit() -> None:
    cfg = DdpgConfig(net=SMALL, **TD3)
    a, b = Ddpg(cfg, seed=4), Ddpg(cfg, seed=99)
    batches = [_batch(seed=k) for k in range(6)]
    for batch in batches[:3]:
        a.update(batch)
    b.load_state_dict(copy.deepcopy(a.state_dict()))
    for batch in batches[3:]:
        la, lb = a.update(batch), b.update(batch)
        assert la == lb
    assert all(torch.equal(v, b.actor.state_dict()[k]) for k, v in a.actor.state_dict().items())


def test_td3_learns_a_one_step_bandit() -> None:
    """Reward = −(v − 0.2)² − (ω − 0.6)² on terminal transitions: the actor moves to (0.2, 0.6)."""
    rng = np.random.default_rng(5)
    agent = Ddpg(DdpgConfig(net=SMALL, actor_lr=5e-4, critic_lr=3e-3, critic_l2=0.0,
                            actor_preact_l2=1e-3, **TD3),
                 seed=5)
    obs = _batch(b=64, seed=5)["obs"]
    with torch.no_grad():
        start = agent.actor(obs).mean(0)
    for _ in range(400):
        act = torch.from_numpy(rng.uniform([0, -1], [1, 1], (64, 2)).astype(np.float32))
        r = -(act[:, 0] - 0.2) ** 2 - (act[:, 1] - 0.6) ** 2
        agent.update({"obs": obs, "next_obs": obs, "actions": act, "rewards": r,
                      "terminated": torch.ones(64)})
    with torch.no_grad():
        end = agent.actor(obs).mean(0)
    dist = lambda a: float((a[0] - 0.2) ** 2 + (a[1] - 0.6) ** 2)  # noqa: E731
    assert dist(end) < 0.25 * dist(start)
