"""DDPG building blocks: replay, soft update, TD target (truncation), noise, networks, files."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import torch

from eeslam.agents.checkpoint import load_policy, save_policy
from eeslam.agents.ddpg import (
    Ddpg,
    DdpgConfig,
    config_from_dict,
    config_to_dict,
    soft_update,
    td_target,
)
from eeslam.agents.networks import Actor, NetConfig, PatchConv, preprocess_obs
from eeslam.agents.noise import OUNoise
from eeslam.agents.replay import ReplayBuffer
from eeslam.errors import EeslamInputError

torch.set_num_threads(1)
SMALL = NetConfig(hidden=32, map_features=16, conv_channels=(4, 8))
SHAPES = {"scan": (180,), "prev_action": (2,), "map": (1, 16, 16)}


def _obs(b: int, rng: np.random.Generator, value: float | None = None) -> dict[str, np.ndarray]:
    f = (lambda *s: np.full(s, value)) if value is not None else (lambda *s: rng.random(s))
    return {"scan": f(b, 180), "prev_action": f(b, 2), "map": f(b, 1, 16, 16)}


def test_replay_ring_buffer_overwrites_oldest_and_samples_tensors() -> None:
    rng = np.random.default_rng(0)
    rb = ReplayBuffer(5, SHAPES)
    for k in range(3):
        o = _obs(2, rng, value=float(k) / 4)
        rb.add(o, o, np.full((2, 2), k), np.full(2, float(k)), np.array([k == 2, False]))
    assert len(rb) == 5 and rb.pos == 1
    assert rb.rewards.tolist() == [2.0, 0.0, 1.0, 1.0, 2.0]     # slot 0 overwritten
    assert rb.terminated.tolist() == [False, False, False, False, True]
    b = rb.sample(64, rng)
    assert b["obs"]["map"].shape == (64, 1, 16, 16) and b["obs"]["map"].dtype == torch.float32
    assert set(np.unique(b["rewards"].numpy())) <= {0.0, 1.0, 2.0}
    assert torch.all(b["obs"]["scan"][:, 0] == b["rewards"] / 4)  # rows stay aligned
    rb2 = ReplayBuffer(5, SHAPES)
    rb2.load_state_dict(rb.state_dict())
    assert rb2.pos == rb.pos and np.array_equal(rb2.obs["scan"], rb.obs["scan"])
    with pytest.raises(ValueError):
        ReplayBuffer(0 + 1, SHAPES).sample(1, rng)


def _fill(rb: ReplayBuffer, rewards: list[float], rng: np.random.Generator) -> None:
    for r in rewards:
        o = _obs(1, rng, value=r)
        rb.add(o, o, np.full((1, 2), r), np.array([r]), np.array([False]))


def test_replay_resumes_into_a_larger_buffer_oldest_first() -> None:
    rng = np.random.default_rng(0)
    unwrapped, wrapped = ReplayBuffer(4, SHAPES), ReplayBuffer(4, SHAPES)
    _fill(unwrapped, [0.0, 1.0, 2.0, 3.0], rng)          # full, nothing overwritten
    _fill(wrapped, [0.0, 1.0, 2.0, 3.0, 4.0, 5.0], rng)  # slots 0-1 overwritten by 4, 5
    uninterrupted = ReplayBuffer(8, SHAPES)
    _fill(uninterrupted, [0.0, 1.0, 2.0, 3.0], rng)
    grown = ReplayBuffer(8, SHAPES)
    grown.load_state_dict(unwrapped.state_dict())
    assert (grown.pos, len(grown)) == (uninterrupted.pos, len(uninterrupted))
    for name in ("rewards", "actions", "terminated"):
        assert np.array_equal(getattr(grown, name), getattr(uninterrupted, name))
    assert np.array_equal(grown.obs["map"], uninterrupted.obs["map"])
    s1, s2 = np.random.default_rng(5), np.random.default_rng(5)
    assert torch.equal(grown.sample(16, s1)["rewards"], uninterrupted.sample(16, s2)["rewards"])
    state = wrapped.state_dict()                        # views: torch.save copies nothing
    assert np.shares_memory(np.asarray(state["obs"]["map"]), wrapped.obs["map"])
    grown.load_state_dict(state)
    assert grown.rewards[:4].tolist() == [2.0, 3.0, 4.0, 5.0] and grown.pos == 4
    assert grown.obs["scan"][:4, 0].tolist() == [2.0, 3.0, 4.0, 5.0]
    _fill(grown, [6.0], rng)
    assert grown.rewards[4] == 6.0 and len(grown) == 5
    with pytest.raises(ValueError, match="grow, not shrink"):
        ReplayBuffer(2, SHAPES).load_state_dict(wrapped.state_dict())


def test_soft_update_is_polyak_average() -> None:
    a, b = torch.nn.Linear(3, 2), torch.nn.Linear(3, 2)
    wa, wb = a.weight.detach().clone(), b.weight.detach().clone()
    soft_update(list(a.parameters()), list(b.parameters()), tau=0.1)
    assert torch.allclose(a.weight, 0.9 * wa + 0.1 * wb)
    soft_update(list(a.parameters()), list(b.parameters()), tau=1.0)
    assert torch.allclose(a.weight, wb)


def test_td_target_bootstraps_on_truncation_not_on_termination() -> None:
    r = torch.tensor([1.0, 1.0])
    q_next = torch.tensor([10.0, 10.0])
    y = td_target(r, torch.tensor([0.0, 1.0]), q_next, gamma=0.9)   # [truncated/alive, terminal]
    assert y.tolist() == pytest.approx([10.0, 1.0])


def test_update_moves_critic_towards_target() -> None:
    rng = np.random.default_rng(1)
    agent = Ddpg(DdpgConfig(net=SMALL, critic_lr=3e-2, gamma=0.0, critic_l2=0.0), seed=0)
    rb = ReplayBuffer(256, SHAPES)
    o = _obs(256, rng)
    rb.add(o, o, rng.uniform(0, 1, (256, 2)), np.full(256, 0.5), np.zeros(256, bool))
    first = agent.update(rb.sample(64, rng))["losses/critic"]
    for _ in range(40):
        last = agent.update(rb.sample(64, rng))["losses/critic"]
    assert last < 0.1 * first                       # Q -> 0.5 with gamma = 0
    assert agent.n_updates == 41


def test_actor_heads_are_bounded() -> None:
    actor = Actor(SMALL)
    with torch.no_grad():
        for p in actor.head.parameters():
            p.mul_(1e4)                              # saturate the heads
        x = {k: torch.from_numpy(v.astype(np.float32))
             for k, v in _obs(32, np.random.default_rng(2)).items()}
        a = actor(x)
    assert a.shape == (32, 2)
    assert float(a[:, 0].min()) >= 0.0 and float(a[:, 0].max()) <= 1.0
    assert float(a[:, 1].min()) >= -1.0 and float(a[:, 1].max()) <= 1.0


def test_patch_conv_equals_conv2d() -> None:
    pc = PatchConv(3, 5, 2)
    conv = torch.nn.Conv2d(3, 5, 2, stride=2)
    with torch.no_grad():
        conv.weight.copy_(pc.lin.weight.view(5, 3, 2, 2))
        conv.bias.copy_(pc.lin.bias)
    x = torch.randn(4, 3, 8, 8)
    ref = conv(x).permute(0, 2, 3, 1)
    assert torch.allclose(pc(x.permute(0, 2, 3, 1)), ref, atol=1e-5)


def test_preprocess_pools_the_map() -> None:
    m = np.zeros((1, 64, 64), np.float32)
    m[0, :4, :4] = 1.0
    out = preprocess_obs({"scan": np.ones(180), "prev_action": np.zeros(2), "map": m},
                         NetConfig(map_pool=4))
    assert out["map"].shape == (1, 1, 16, 16) and out["scan"].shape == (1, 180)
    assert out["map"][0, 0, 0, 0] == 1.0 and out["map"].sum() == 1.0
    m[0, 4, 4] = 1.0                   # one cell: averaged away by "mean", kept by "max"
    layers = preprocess_obs({"scan": np.ones(180), "prev_action": np.zeros(2), "map": m},
                            NetConfig(map_pool=4, map_pool_mode="max"))
    assert layers["map"][0, 0, 1, 1] == 1.0


def test_ou_noise_is_seeded_mean_reverting_and_resettable() -> None:
    a = OUNoise((2, 2), np.random.default_rng(3)).sample()
    b = OUNoise((2, 2), np.random.default_rng(3)).sample()
    assert np.array_equal(a, b)
    n = OUNoise((1, 1), np.random.default_rng(4), sigma=0.0, theta=0.5)
    n.state[:] = 1.0
    assert n.sample()[0, 0] == pytest.approx(0.5)
    n.reset(np.array([True]))
    assert n.state[0, 0] == 0.0
    xs = np.concatenate([OUNoise((1, 1), np.random.default_rng(5)).sample() for _ in range(1)])
    assert xs.shape == (1, 1)


def test_policy_checkpoint_roundtrip_and_bad_files(tmp_path: Path) -> None:
    cfg = DdpgConfig(net=SMALL)
    assert config_from_dict(config_to_dict(cfg)) == cfg
    agent = Ddpg(cfg, seed=0)
    path = tmp_path / "policy.pt"
    save_policy(path, agent.actor, cfg, {"global_step": 7})
    actor, cfg2, meta = load_policy(path)
    assert cfg2 == cfg and meta["global_step"] == 7
    for k, v in agent.actor.state_dict().items():
        assert torch.equal(actor.state_dict()[k], v)
    with pytest.raises(EeslamInputError, match="checkpoint"):
        load_policy(tmp_path / "missing.pt")
    (tmp_path / "junk.pt").write_bytes(b"not a torch file")
    with pytest.raises(EeslamInputError) as e:
        load_policy(tmp_path / "junk.pt")
    assert e.value.path == str(tmp_path / "junk.pt") and e.value.field == "checkpoint"
    blob = torch.load(path, weights_only=True)
    blob["ddpg_config"]["net"]["hidden"] = 64            # weights no longer fit
    torch.save(blob, tmp_path / "misfit.pt")
    with pytest.raises(EeslamInputError) as e:
        load_policy(tmp_path / "misfit.pt")
    assert e.value.field == "actor"
    blob["format"] = "something-else"
    torch.save(blob, tmp_path / "fmt.pt")
    with pytest.raises(EeslamInputError) as e:
        load_policy(tmp_path / "fmt.pt")
    assert e.value.field == "format"
