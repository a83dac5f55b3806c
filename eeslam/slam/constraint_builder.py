"""Loop-closure constraint matching (Cartographer's ``ConstraintBuilder2D``; Hess et al., ICRA
2016, §V-B/C).

Two searches of a node's scan against a finished submap, both branch and bound over the
submap's precomputed pyramid, restricted to poses that keep the whole scan inside the submap's
cropped grid (Cartographer's ``SearchParameters::ShrinkToFit``; optional for the local search),
followed by the least-squares refinement of Eq. (13):

* :func:`match_local` — ``MaybeAddConstraint``: a window (``±linear_window_m``,
  ``±angular_window_rad``) around the pose the current graph estimate predicts.
* :func:`match_full_submap` — ``MaybeAddGlobalConstraint`` / ``MatchFullSubmap``: no initial
  pose at all; the window is the whole submap (centred on its grid, half-size = the larger grid
  half-extent) and every rotation (``±π``), accepted only above the stricter
  ``global_localization_min_score``.

Both return the matched node pose in the submap's grid (= local SLAM) frame, or ``None``.
"""

from __future__ import annotations

import math

import numpy as np

from eeslam.slam.scan_matching import branch_and_bound, refine_pose
from eeslam.slam.scan_points import transform_points
from eeslam.slam.submaps import Submap


class FixedRatioSampler:
    """Cartographer's ``FixedRatioSampler``: :meth:`pulse` is True for a fraction ``ratio`` of
    the calls, deterministically and evenly spread (``ratio = 0``: never)."""

    def __init__(self, ratio: float) -> None:
        self.ratio = float(ratio)
        self.n_pulses = 0
        self.n_samples = 0

    def pulse(self) -> bool:
        self.n_pulses += 1
        if self.n_samples < self.ratio * self.n_pulses:
            self.n_samples += 1
            return True
        return False


def _refine(sm: Submap, pts: np.ndarray, pose: np.ndarray, w_occ: float, iters: int,
            unknown: float | None = None) -> np.ndarray:
    """Occupied-space-only refinement of a branch-and-bound match (no priors, as Cartographer's
    constraint builder uses the match itself as the Ceres start); never-observed cells score
    ``unknown`` (``None``: the grid's ``p_min``)."""
    if iters <= 0:
        return pose
    g = sm.grid
    wxy = transform_points(pose, pts)
    prob, origin = g.window(wxy.min(axis=0) - 0.5, wxy.max(axis=0) + 0.5, unknown)
    fill = g.p_min if unknown is None else unknown
    return np.asarray(refine_pose(prob, origin, g.resolution_m, pts, pose, pose, w_occ, 0.0, 0.0,
                                  iters, fill))


def match_local(sm: Submap, pts: np.ndarray, guess: np.ndarray, linear_window_m: float,
                angular_window_rad: float, min_score: float, w_occ: float = 1.0,
                iters: int = 0, shrink_to_fit: bool = True, unknown: float | None = None
                ) -> tuple[np.ndarray, float] | None:
    """Match robot-frame points ``pts`` (n, 2) within the window around ``guess`` (3,)
    (submap grid frame); ``(pose, score)`` or ``None`` below ``min_score``. With
    ``shrink_to_fit`` only poses that keep every point inside the submap's cropped grid are
    searched (Cartographer's ``ShrinkToFit``, which its ``MatchWithSearchParameters`` applies
    to every constraint search). ``unknown``: never-observed cells in the refinement (the
    search scores them at ``p_min``)."""
    assert sm.pyramid is not None, "only finished submaps are matched"
    g = sm.grid
    m = branch_and_bound(sm.pyramid, sm.pad, g.origin_xy, g.resolution_m, pts, guess,
                         linear_window_m, angular_window_rad, min_score, g.p_min,
                         shrink_to_fit=shrink_to_fit)
    if m is None:
        return None
    return _refine(sm, pts, m.pose, w_occ, iters, unknown), m.score


def full_submap_window(sm: Submap) -> tuple[np.ndarray, float]:
    """Centre ``(x, y)`` of the submap's (cropped) grid and the linear half-window (m) that
    covers all of it from there."""
    g = sm.grid
    ny, nx = g.log_odds.shape
    centre = g.origin_xy + 0.5 * g.resolution_m * np.array([nx, ny], dtype=np.float64)
    return centre, 0.5 * g.resolution_m * max(nx, ny)


def match_full_submap(sm: Submap, pts: np.ndarray, min_score: float, w_occ: float = 1.0,
                      iters: int = 0) -> tuple[np.ndarray, float] | None:
    """Cartographer's ``MatchFullSubmap``: search the whole submap at every rotation (the
    scan kept inside the grid, as in :func:`match_local`); the result does not depend on any
    estimate of the node's pose."""
    centre, half_m = full_submap_window(sm)
    guess = np.array([centre[0], centre[1], 0.0])
    return match_local(sm, pts, guess, half_m, math.pi, min_score, w_occ, iters)
