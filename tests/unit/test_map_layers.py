"""The map as channels (issue #17): layers, max-pooled crops, the global view, and a DDPG
network that trains and acts on them."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import torch

from eeslam.env.active_slam_env import ActiveSlamEnv
from eeslam.env.map_layers import LayerBits, crop_layers, global_view, layer_bits
from eeslam.env.observation import ObsConfig
from eeslam.sim.testing import box_room_world
from eeslam.types import GridSpec, Pose2D

V2 = ObsConfig(map_channels=("free", "occupied", "unknown", "frontier", "visited"),
               global_cells=16, extras=("completeness", "phase"), too_close="blocked")


def test_layers_frontier_and_a_one_cell_wall_survive_the_crop() -> None:
    spec = GridSpec(0.05, 0.0, 0.0, 100, 100)
    data = np.full(spec.shape, -1, dtype=np.int8)
    data[:, :50] = 0                         # free west half, unknown east half
    data[40:60, 30] = 100                    # a one-cell wall (0.05 m) in the free half
    visited = np.zeros(spec.shape, dtype=bool)
    visited[10, 10] = True
    names = ("free", "occupied", "unknown", "frontier", "visited")
    bits = layer_bits(data, visited)
    exact = global_view(bits, names, spec, Pose2D(0.5, 0.5, 0.0), 100)  # 1-cell blocks
    np.testing.assert_array_equal(exact[0], data == 0)
    np.testing.assert_array_equal(exact[1], data == 100)
    np.testing.assert_array_equal(exact[2], data == -1)
    assert exact[3].sum() == 100 and exact[3][:, 49].all()     # frontier: the last free column
    assert exact[4].sum() == 1 and exact[4][10, 10] == 1.0
    assert exact[5][10, 10] == 1.0                             # the robot's block
    pose = Pose2D(1.25, 2.5, 0.0)            # facing +x, the wall (x = 1.5 m) 0.25 m ahead
    crop = crop_layers(bits, ("occupied",), spec, pose, 32, 0.1)   # 0.1 m over 0.05 m
    # row i is x_fwd = (i + 0.5 - 16) 0.1 m, column j y_left: the 1 m wall is row 18, 10 cells
    assert crop.shape == (1, 32, 32)
    assert crop[0, 18, 11:21].all() and crop[0].sum() == 10
    left = crop_layers(bits, ("occupied",), spec, Pose2D(1.25, 2.5, np.pi / 2), 32, 0.1)
    assert left[0, 11:21, 13].all() and left[0].sum() == 10    # facing +y: 0.25 m to the right
    far = crop_layers(bits, names, spec, Pose2D(-5.0, -5.0, 0.0), 32, 0.1)
    assert not far.any()                     # outside the map every layer reads 0


def test_the_incremental_layer_grid_equals_a_full_recompute_after_every_change() -> None:
    rng = np.random.default_rng(0)
    data = np.full((60, 80), -1, dtype=np.int8)
    visited = np.zeros(data.shape, dtype=bool)
    cache = LayerBits()
    for step in range(40):
        if step == 25:                       # a global change (a loop closure re-renders all)
            data = rng.choice(np.array([-1, 0, 100], np.int8), size=data.shape)
        else:                                # a scan: a small patch changes
            r, c = rng.integers(0, 55), rng.integers(0, 75)
            data[r:r + 5, c:c + 5] = rng.choice(np.array([-1, 0, 100], np.int8), size=(5, 5))
            visited[rng.integers(0, 60), rng.integers(0, 80)] = True
        np.testing.assert_array_equal(cache.update(data, visited), layer_bits(data, visited))
    bigger = np.zeros((70, 90), dtype=np.int8)  # a new world: another shape
    np.testing.assert_array_equal(cache.update(bigger, np.zeros(bigger.shape, bool)),
                                  layer_bits(bigger, np.zeros(bigger.shape, bool)))
    frontier = np.zeros((3, 3), dtype=np.int8)  # one cell turning unknown flips its neighbours
    cache.reset()
    cache.update(frontier, np.zeros((3, 3), bool))
    frontier[1, 1] = -1
    got = cache.update(frontier, np.zeros((3, 3), bool))
    assert got[0, 1] & 8 and got[1, 0] & 8 and not got[0, 0] & 8


def test_global_view_pools_to_square_blocks_and_marks_the_robot() -> None:
    spec = GridSpec(0.05, 0.0, 0.0, 120, 60)          # 6 m x 3 m
    data = np.zeros((60, 120), dtype=np.int8)
    data[59, 119] = 100
    view = global_view(layer_bits(data, np.zeros(data.shape, bool)), ("occupied",), spec,
                       Pose2D(0.1, 0.1, 0.0), 8)
    assert view.shape == (2, 8, 8)
    assert view[0].sum() == 1 and view[0, 59 // 15, 119 // 15] == 1.0   # blocks of 15 cells
    assert view[1, 0, 0] == 1.0 and view[1].sum() == 1


def test_the_env_observation_and_a_ddpg_network_on_it(tmp_path: Path) -> None:
    from eeslam.agents.checkpoint import load_policy
    from eeslam.agents.ddpg import DdpgConfig
    from eeslam.agents.ddpg_algorithm import DdpgAlgorithm, net_for_observation
    from eeslam.agents.networks import NetConfig

    env = ActiveSlamEnv(box_room_world(4.0, 3.0), obs_cfg=V2, max_episode_steps=50)
    obs, _ = env.reset(seed=0)
    assert env.observation_space.contains(obs)
    assert obs["map"].shape == (5, 64, 64) and obs["global_map"].shape == (6, 16, 16)
    for _ in range(5):
        obs, *_ = env.step(np.array([1.0, 0.0], np.float32))
    assert obs["map"][4].any()                            # the path so far
    assert obs["extras"][0] == pytest.approx(env.policy_input().completeness)
    net = net_for_observation(NetConfig(hidden=32, map_features=16, conv_channels=(4, 8),
                                        map_pool_mode="max"), env.observation_space)
    assert (net.map_channels, net.global_channels, net.n_extras) == (5, 6, 2)
    algo = DdpgAlgorithm(DdpgConfig(net=net, batch_size=8), 1, seed=0, buffer_size=100)
    batch = {k: v[None] for k, v in obs.items()}
    for _ in range(10):
        a = algo.act(batch, True, 0)
        nxt, r, term, _, _ = env.step(a[0])
        algo.observe(batch, {k: v[None] for k, v in nxt.items()}, a, np.array([r], np.float32),
                     np.array([term]), np.array([term]))
        batch = {k: v[None] for k, v in nxt.items()}
    losses = algo.update(0)
    assert all(np.isfinite(v) for v in losses.values())
    algo.save_policy(tmp_path / "policy.pt", {})
    actor, cfg, _ = load_policy(tmp_path / "policy.pt")
    assert cfg.net == net
    from eeslam.agents.networks import preprocess_obs

    with torch.no_grad():
        out = actor({k: torch.from_numpy(v) for k, v in preprocess_obs(obs, net).items()})
    assert out.shape == (1, 2) and torch.isfinite(out).all()
