"""DDS as a trained baseline: the scan-information covariance, the stop rule, the reward scale."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from hydra import compose, initialize_config_dir

from baselines.d3qn.policy import D3QNPolicy
from baselines.d3qn.reward import d_optimality, dopt_reward
from eeslam.env.active_slam_env import ActiveSlamEnv
from eeslam.sim.testing import box_room_world
from eeslam.slam.oracle import OracleSlam
from eeslam.slam.scan_information import scan_information_covariance

CONF = Path(__file__).resolve().parents[2] / "eeslam" / "conf"
ANGLES = np.linspace(-np.pi, np.pi, 360, endpoint=False)


def _corridor(half_width_m: float) -> np.ndarray:
    with np.errstate(divide="ignore"):
        r = half_width_m / np.abs(np.sin(ANGLES))
    return np.where(r < 3.5, r, np.inf)


def _room(half_side_m: float) -> np.ndarray:
    return half_side_m / np.maximum(np.abs(np.cos(ANGLES)), np.abs(np.sin(ANGLES)))


def test_a_corridor_leaves_its_axis_to_the_prior_and_a_room_fixes_the_pose() -> None:
    cor = scan_information_covariance(_corridor(0.5), ANGLES, 3.5)
    room = scan_information_covariance(_room(1.0), ANGLES, 3.5)
    assert np.sqrt(cor[0, 0]) > 0.99                     # along the corridor: prior only
    assert np.sqrt(cor[1, 1]) < 1e-3 and np.sqrt(room[0, 0]) < 1e-3
    assert d_optimality(cor) > 50 * d_optimality(room)
    empty = scan_information_covariance(np.full(360, np.inf), ANGLES, 3.5)
    np.testing.assert_allclose(empty, np.eye(3))
    assert np.allclose(room, room.T) and np.all(np.linalg.eigvalsh(room) > 0)


def test_shipped_eta_spreads_the_reward_over_the_measured_range_of_d() -> None:
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose("train", overrides=["agent=d3qn_dopt"])
    eta = float(cfg.agent.train.reward.eta)
    cov_lo, cov_hi = np.eye(3) * 4.7e-7, np.eye(3) * 2.8e-6     # 5th / 95th percentile of D
    r_lo, _ = dopt_reward(cov_lo, False, eta, -100.0)
    r_hi, _ = dopt_reward(cov_hi, False, eta, -100.0)
    assert r_lo - r_hi > 0.5 and 0.0 < r_hi < r_lo < 1.0
    assert dopt_reward(cov_lo, True, eta, -100.0)[0] == -100.0


def test_oracle_scan_information_covariance_varies_with_the_place() -> None:
    world = box_room_world(6.0, 1.2)          # a corridor-like room
    env = ActiveSlamEnv(world, slam=OracleSlam(covariance_model="scan_information"))
    env.reset(seed=0)
    d0 = d_optimality(env.slam.covariance)
    fixed = ActiveSlamEnv(world, slam=OracleSlam())
    fixed.reset(seed=0)
    assert abs(d_optimality(fixed.slam.covariance) - 1e-4) < 1e-12 and d0 < 1e-5


def test_env_stops_on_a_completeness_plateau() -> None:
    env = ActiveSlamEnv(box_room_world(3.0, 2.5), plateau_steps=20, plateau_min_gain=0.01,
                        max_episode_steps=500)
    env.reset(seed=0)
    steps = 0
    while steps < 100:
        _, _, term, trunc, info = env.step(np.zeros(2, np.float32))   # standing still
        steps += 1
        if term or trunc:
            break
    assert term and info["termination"] == "plateau" and 20 <= steps < 60


def test_policy_stop_rule_matches_the_training_env(tmp_path: Path) -> None:
    pol = D3QNPolicy.__new__(D3QNPolicy)
    pol.done_threshold, pol.plateau_steps, pol.plateau_min_gain = 0.95, 3, 0.01
    pol._plateau, pol._steps = (0.0, 0), 0
    assert [pol._stop(c) for c in (0.1, 0.105, 0.105, 0.105)] == [None, None, None, "plateau"]
    pol._plateau, pol._steps = (0.0, 0), 0
    assert pol._stop(0.96) == "map_done"


def test_revalidation_runs_every_policy_from_the_same_random_starts(tmp_path: Path,
                                                                    capsys: Any) -> None:
    from baselines.d3qn.revalidate import main, revalidate

    shipped = CONF.parent / "checkpoints" / "d3qn_dopt" / "policy.pt"
    first, again = revalidate([shipped, shipped], starts=1, first_seed=1000)
    assert first == again and first["episodes"] == 4          # four worlds, one start each
    assert set(first["worlds"]) == {"tb3_world", "tb3_house", "tb3_dqn_stage4", "houseexpo_1451"}
    other = revalidate([shipped], starts=1, first_seed=1001)[0]
    assert other["completeness"] != first["completeness"]     # another seed, other starts
    noisy, noisy_again = (revalidate([shipped], starts=1, first_seed=1000, epsilon=1.0)[0]
                          for _ in range(2))
    assert noisy == noisy_again and noisy["epsilon"] == 1.0    # a seeded ε stream
    assert noisy["worlds"] != first["worlds"]                  # ... that changes what it does
    bad = tmp_path / "policy.pt"
    bad.write_bytes(b"not a checkpoint")
    assert main([str(bad), "--starts", "1"]) == 2
    assert str(bad) in capsys.readouterr().err
    assert main([str(shipped), "--epsilon", "1.5"]) == 2
