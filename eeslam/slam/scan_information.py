"""Pose covariance of one laser scan from its Fisher information (point-to-line model).

Censi, "An accurate closed-form estimate of ICP's covariance", ICRA 2007 (the Hessian form):
each valid beam end point ``p_i`` (sensor frame) with unit surface normal ``n_i`` (from its two
neighbours) constrains the pose through the point-to-line residual ``n_iᵀ (R(θ) p_i + t - q_i)``,
whose Jacobian at the true pose is ``J_i = [n_x, n_y, n_iᵀ (-p_y, p_x)]``. The information of the
scan is ``Σ J_iᵀ J_i / σ_r²``; a weak prior ``diag(prior_std)⁻²`` keeps it invertible when the
scan constrains a direction not at all (a corridor along its axis, an empty scan). The returned
covariance is ``(I + prior)⁻¹``: small where the scan sees structure in many directions, large
along a corridor or in open space. Units: m², m·rad, rad² (``x, y, yaw``).

The oracle mapper reports it (``covariance_model: scan_information``) so that DDS's D-optimality
reward can be trained at oracle speed with a covariance that depends on where the robot is
(docs/ASSUMPTIONS.md, "DDS as a trained baseline").
"""

from __future__ import annotations

import numpy as np


def scan_information_covariance(
    ranges_m: np.ndarray,
    angles_rad: np.ndarray,
    range_max_m: float,
    range_std_m: float = 0.01,
    prior_std_m: float = 1.0,
    prior_yaw_std_rad: float = 1.0,
    max_gap_m: float = 0.3,
) -> np.ndarray:
    """The ``(3, 3)`` float64 covariance of a pose fixed by one scan.

    Parameters
    ----------
    ranges_m, angles_rad
        ``(n,)`` ranges (``+inf`` = no return) and beam angles of the scan.
    range_max_m
        Ranges at or beyond this are no return.
    range_std_m
        Standard deviation of one range (m).
    prior_std_m, prior_yaw_std_rad
        Standard deviations of the prior that bounds unconstrained directions.
    max_gap_m
        Neighbours farther apart than this do not define a surface normal.

    >>> a = np.linspace(-np.pi, np.pi, 360, endpoint=False)
    >>> cov = scan_information_covariance(np.full(360, np.inf), a, 3.5)
    >>> bool(np.allclose(cov, np.eye(3)))
    True
    """
    r = np.asarray(ranges_m, dtype=np.float64)
    a = np.asarray(angles_rad, dtype=np.float64)
    ok = np.isfinite(r) & (r < range_max_m)
    px, py = np.where(ok, r, 0.0) * np.cos(a), np.where(ok, r, 0.0) * np.sin(a)
    tx = np.roll(px, -1) - np.roll(px, 1)
    ty = np.roll(py, -1) - np.roll(py, 1)
    norm = np.hypot(tx, ty)
    good = ok & np.roll(ok, 1) & np.roll(ok, -1) & (norm > 1e-9) & (norm <= 2.0 * max_gap_m)
    safe = np.where(good, norm, 1.0)
    nx, ny = -ty / safe, tx / safe
    jac = np.stack([nx, ny, nx * (-py) + ny * px], axis=1)[good]
    info = jac.T @ jac / range_std_m**2
    info += np.diag([prior_std_m**-2, prior_std_m**-2, prior_yaw_std_rad**-2])
    cov = np.linalg.inv(info)
    return np.asarray(0.5 * (cov + cov.T), dtype=np.float64)
