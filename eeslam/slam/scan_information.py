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

import numba
import numpy as np


@numba.njit(cache=True)
def _information(r: np.ndarray, a: np.ndarray, range_max_m: float, max_gap_m: float
                 ) -> np.ndarray:
    """Upper triangle of ``Σ J_iᵀ J_i`` over beams with a valid surface normal, (6,)."""
    n = r.shape[0]
    px = np.zeros(n)
    py = np.zeros(n)
    ok = np.zeros(n, dtype=np.bool_)
    for i in range(n):
        if np.isfinite(r[i]) and r[i] < range_max_m:
            ok[i] = True
            px[i] = r[i] * np.cos(a[i])
            py[i] = r[i] * np.sin(a[i])
    out = np.zeros(6)
    for i in range(n):
        lo, hi = (i - 1) % n, (i + 1) % n
        if not (ok[i] and ok[lo] and ok[hi]):
            continue
        tx, ty = px[hi] - px[lo], py[hi] - py[lo]
        norm = np.sqrt(tx * tx + ty * ty)
        if norm <= 1e-9 or norm > 2.0 * max_gap_m:
            continue
        nx, ny = -ty / norm, tx / norm
        jt = -nx * py[i] + ny * px[i]
        out[0] += nx * nx
        out[1] += nx * ny
        out[2] += nx * jt
        out[3] += ny * ny
        out[4] += ny * jt
        out[5] += jt * jt
    return out


def _inverse_sym3(m: np.ndarray) -> np.ndarray:
    """Inverse of a symmetric positive definite 3×3 given as its upper triangle (6,)."""
    a, b, c, d, e, f = (float(v) for v in m)
    c00, c01, c02 = d * f - e * e, c * e - b * f, b * e - c * d
    c11, c12, c22 = a * f - c * c, b * c - a * e, a * d - b * b
    det = a * c00 + b * c01 + c * c02
    return np.array([[c00, c01, c02], [c01, c11, c12], [c02, c12, c22]]) / det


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
    r = np.ascontiguousarray(ranges_m, dtype=np.float64)
    a = np.ascontiguousarray(angles_rad, dtype=np.float64)
    info = _information(r, a, float(range_max_m), float(max_gap_m)) / range_std_m**2
    info[0] += prior_std_m**-2
    info[3] += prior_std_m**-2
    info[5] += prior_yaw_std_rad**-2
    return _inverse_sym3(info)
