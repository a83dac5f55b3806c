"""D-optimality criterion and the DDS reward on known covariances."""

from __future__ import annotations

import numpy as np
import pytest

from baselines.d3qn.reward import DOptimalityReward, d_optimality, dopt_reward
from eeslam.env.reward_base import RewardContext, RewardFn
from eeslam.types import Pose2D, Scan


def test_d_optimality_of_diagonal_and_rotated_covariances() -> None:
    assert d_optimality(np.diag([1.0, 4.0, 16.0])) == pytest.approx(4.0)
    assert d_optimality(np.eye(3) * 0.01) == pytest.approx(0.01)
    th = 0.7
    r = np.array([[np.cos(th), -np.sin(th), 0.0], [np.sin(th), np.cos(th), 0.0], [0.0, 0.0, 1.0]])
    cov = r @ np.diag([0.04, 0.01, 0.0025]) @ r.T
    assert d_optimality(cov) == pytest.approx((0.04 * 0.01 * 0.0025) ** (1.0 / 3.0))
    # D is the geometric mean of the eigenvalues: det(cov)^(1/n)
    a = np.random.default_rng(0).normal(size=(3, 3))
    spd = a @ a.T + 0.1 * np.eye(3)
    assert d_optimality(spd) == pytest.approx(np.linalg.det(spd) ** (1.0 / 3.0))
    assert d_optimality(5.0 * spd) == pytest.approx(5.0 * d_optimality(spd))


def test_d_optimality_floors_singular_and_rejects_bad_input() -> None:
    assert d_optimality(np.zeros((3, 3)), eig_floor=1e-9) == pytest.approx(1e-9)
    with pytest.raises(ValueError):
        d_optimality(np.ones((2, 3)))
    with pytest.raises(ValueError):
        d_optimality(np.full((3, 3), np.nan))


def test_dopt_reward_values() -> None:
    cov = np.eye(3) * 0.01
    r, d = dopt_reward(cov, False, eta=0.01, collision_reward=-100.0)
    assert d == pytest.approx(0.01) and r == pytest.approx(np.tanh(1.0))
    r_big, _ = dopt_reward(cov * 100.0, False, 0.01, -100.0)
    assert r_big == pytest.approx(np.tanh(0.01)) and r_big < r
    assert dopt_reward(cov, True, 0.01, -100.0)[0] == -100.0


def _ctx(cov: np.ndarray, collided: bool) -> RewardContext:
    scan = Scan(np.full(4, 1.0), 0.0, np.pi / 2, 0.12, 3.5)
    p = Pose2D(0.0, 0.0, 0.0)
    return RewardContext(scan, scan, p, p, np.zeros(2), 0.2, 0.1, 0.2, collided, 1.0, cov, 3)


def test_reward_fn_plugin() -> None:
    fn = DOptimalityReward()
    assert isinstance(fn, RewardFn)
    fn.reset()
    r, terms = fn(_ctx(np.diag([1e-4, 1e-4, 1e-4]), False))
    assert r == pytest.approx(np.tanh(0.01 / 1e-4))
    assert terms["d_opt"] == pytest.approx(1e-4) and terms["dopt_reward"] == r
    assert fn(_ctx(np.eye(3), True))[0] == -100.0


def test_d_optimality_is_bit_for_bit_the_textbook_formula() -> None:
    """The leaner arithmetic (sum / n for np.mean) changes no bit of D."""
    rng = np.random.default_rng(0)
    for _ in range(200):
        a = rng.standard_normal((3, 3)) * 10.0 ** rng.uniform(-4, 1)
        cov = a @ a.T
        sym = 0.5 * (cov + cov.T)
        ref = float(np.exp(np.mean(np.log(np.maximum(np.linalg.eigvalsh(sym), 1e-12)))))
        assert d_optimality(cov) == ref
