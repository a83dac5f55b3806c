"""D3QN pieces: dueling network, scan down-sampling, actions, prioritised replay, checkpoints,
and a tiny deterministic training run with resume (on a stub env)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import torch

from baselines.d3qn.checkpoint import FORMAT, load_qnet, save_atomic
from baselines.d3qn.networks import (
    D3QNModelConfig,
    DuelingQNet,
    action_table,
    build_qnet,
    downsample_scan,
)
from baselines.d3qn.policy import D3QNPolicy
from baselines.d3qn.replay import PrioritizedReplay
from eeslam.errors import EeslamInputError


def test_dueling_head_mean_advantage_is_zero() -> None:
    torch.manual_seed(0)
    net = DuelingQNet(8, 3, (16,))
    x = torch.randn(5, 8)
    q = net(x)
    assert q.shape == (5, 3)
    v = net.value(net.torso(x))
    torch.testing.assert_close(q.mean(dim=1, keepdim=True), v)


def test_downsample_and_action_table() -> None:
    s = np.linspace(1.0, 0.0, 180, dtype=np.float32)
    d = downsample_scan(s, 36)
    assert d.shape == (36,) and d.dtype == np.float32
    assert d[0] == pytest.approx(s[4]) and d[-1] == pytest.approx(0.0)
    with pytest.raises(ValueError):
        downsample_scan(s, 7)
    t = action_table(D3QNModelConfig(), 0.22, 2.84)
    want = [[1.0, 0.0], [0.05 / 0.22, 0.3 / 2.84], [0.05 / 0.22, -0.3 / 2.84]]
    np.testing.assert_allclose(t, want, rtol=1e-6)


def test_prioritized_replay_prefers_high_priority() -> None:
    buf = PrioritizedReplay(100, 2, alpha=1.0)
    for i in range(100):
        buf.add(np.full(2, i, np.float32), i % 3, float(i), np.zeros(2, np.float32), i == 99)
    buf.update_priorities(np.arange(100), np.where(np.arange(100) == 7, 10.0, 0.1))
    b = buf.sample(64, beta=0.4, rng=np.random.default_rng(0))
    assert 0.35 < (b.index == 7).mean() < 0.65  # P = 10 / 19.9; uniform would be 0.01
    assert b.weight.max() == pytest.approx(1.0)
    assert b.weight[b.index == 7].min() < b.weight[b.index != 7].min()
    other = PrioritizedReplay(100, 2)
    other.load_state_dict(buf.state_dict())
    np.testing.assert_array_equal(other.priority, buf.priority)
    assert other.size == 100 and other.pos == buf.pos


def _write_policy(path: Path, cfg: D3QNModelConfig) -> None:
    save_atomic({"format": FORMAT, "model_config": cfg.to_dict(),
                 "q_net": build_qnet(cfg).state_dict()}, path)


def test_checkpoint_errors_name_file_and_field(tmp_path: Path) -> None:
    good = tmp_path / "policy.pt"
    _write_policy(good, D3QNModelConfig())
    net, mc, _ = load_qnet(good)
    assert mc == D3QNModelConfig()
    corrupt = tmp_path / "corrupt.pt"
    corrupt.write_bytes(good.read_bytes()[:100])
    with pytest.raises(EeslamInputError) as e:
        D3QNPolicy(str(corrupt))
    assert e.value.field == "checkpoint" and e.value.path == str(corrupt)
    data = torch.load(good, weights_only=False)
    data["model_config"]["hidden"] = [64]  # weights of (256, 256) do not fit
    mismatch = tmp_path / "mismatch.pt"
    torch.save(data, mismatch)
    with pytest.raises(EeslamInputError) as e:
        load_qnet(mismatch)
    assert e.value.field == "q_net" and "mismatch.pt" in str(e.value)
    wrong = tmp_path / "wrong.pt"
    torch.save({"format": "other"}, wrong)
    with pytest.raises(EeslamInputError) as e:
        load_qnet(wrong)
    assert e.value.field == "format"
    with pytest.raises(EeslamInputError):
        load_qnet(tmp_path / "missing.pt")


def test_sum_tree_samples_as_the_cumulative_sum_and_rebuilds_bit_for_bit() -> None:
    from baselines.d3qn.sum_tree import find_prefix, leaf_count, rebuild, set_leaves

    rng = np.random.default_rng(3)
    n = 1000
    tree = np.zeros(2 * leaf_count(n))
    assert tree.shape[0] == 2048
    p = rng.random(n) ** 3
    for start in range(0, n, 64):                       # incremental writes, in batches
        idx = np.arange(start, min(start + 64, n))
        set_leaves(tree, idx, p[idx])
    set_leaves(tree, np.array([5, 5]), np.array([0.3, 0.7]))   # the last write wins
    p[5] = 0.7
    assert tree[1] == pytest.approx(p.sum(), rel=1e-12)
    u = rng.random(5000) * p.sum()
    want = np.minimum(np.searchsorted(np.cumsum(p), u, side="right"), n - 1)
    np.testing.assert_array_equal(find_prefix(tree, u, n), want)
    other = np.zeros_like(tree)
    other[tree.shape[0] // 2:] = tree[tree.shape[0] // 2:]
    rebuild(other)
    np.testing.assert_array_equal(other, tree)          # exact resume rebuilds the same tree
