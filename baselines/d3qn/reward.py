"""D-optimality reward of DDS (Placed & Castellanos, Appl. Sci. 2020, 10, 8386).

``D = exp(mean_i log(lambda_i))`` over the eigenvalues of the 3×3 SLAM pose covariance
(Kiefer's D-optimality criterion in its "geometric mean" form, as used by Carrillo et al. 2012
and by Placed & Castellanos), and the step reward is ``tanh(eta / D)`` with ``eta = 0.01``, or
``collision_reward = -100`` on collision. A small, certain pose gives a reward near 1; a large
uncertainty a reward near 0. Eigenvalues are floored at ``eig_floor`` so that a singular
covariance (a perfect oracle) gives a finite D (docs/ASSUMPTIONS.md, "Baselines").
"""

from __future__ import annotations

import numpy as np

from eeslam.env.reward_base import RewardContext


def d_optimality(cov: np.ndarray, eig_floor: float = 1e-12) -> float:
    """D-optimality ``exp(mean(log(eig(cov))))`` of a symmetric PSD matrix.

    Parameters
    ----------
    cov
        ``(n, n)`` covariance, float64 (units mixed: m², m·rad, rad² for a planar pose).
    eig_floor
        Lower bound applied to each eigenvalue before the logarithm.

    >>> round(d_optimality(np.diag([1.0, 4.0, 16.0])), 6)
    4.0
    """
    c = np.asarray(cov, dtype=np.float64)
    if c.ndim != 2 or c.shape[0] != c.shape[1] or not np.isfinite(c).all():
        raise ValueError(f"covariance must be a finite square matrix, got shape {c.shape}")
    eig = np.linalg.eigvalsh(0.5 * (c + c.T))
    # the mean as np.mean computes it (sum, then divide by the count), without its overhead
    return float(np.exp(np.log(np.maximum(eig, eig_floor)).sum() / eig.shape[0]))


def dopt_reward(cov: np.ndarray, collided: bool, eta: float, collision_reward: float,
                eig_floor: float = 1e-12) -> tuple[float, float]:
    """``(reward, D)``: ``tanh(eta / D)``, or ``collision_reward`` on collision."""
    d = d_optimality(cov, eig_floor)
    if collided:
        return float(collision_reward), d
    return float(np.tanh(eta / d)), d


class DOptimalityReward:
    """The DDS reward as a :class:`~eeslam.env.reward_base.RewardFn` (memoryless).

    Parameters
    ----------
    eta
        Scale of the D-optimality term (0.01, Placed & Castellanos 2020).
    collision_reward
        Reward of a step that ends in a collision (-100).
    eig_floor
        Eigenvalue floor of :func:`d_optimality`.
    """

    def __init__(self, eta: float = 0.01, collision_reward: float = -100.0,
                 eig_floor: float = 1e-12) -> None:
        self.eta = float(eta)
        self.collision_reward = float(collision_reward)
        self.eig_floor = float(eig_floor)

    def reset(self) -> None:
        """Nothing to forget."""
        return None

    def __call__(self, ctx: RewardContext) -> tuple[float, dict[str, float]]:
        r, d = dopt_reward(ctx.pose_cov, ctx.collided, self.eta, self.collision_reward,
                           self.eig_floor)
        return r, {"d_opt": d, "dopt_reward": r}
