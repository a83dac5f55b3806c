"""Cartographer submaps (Hess et al., ICRA 2016, §IV-B) and their rendering into one grid.

A submap is a :class:`ProbabilityGrid` in the local SLAM frame whose pose is ``(x, y, 0)`` at the
first inserted scan's position (the grid is axis-aligned with the local frame). Two submaps are
active at a time; every scan goes into both, a new one starts every ``scans_per_submap / 2``
scans, and a submap with ``scans_per_submap`` scans is *finished*: cropped and given the
max-pooled pyramid the loop-closure branch-and-bound searches.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numba as nb
import numpy as np

from eeslam.slam.grid_update import logit
from eeslam.slam.probability_grid import ProbabilityGrid
from eeslam.slam.scan_matching import precompute_pyramid
from eeslam.types import GridSpec


class Submap:
    """One submap: the grid, its local pose and the ids of the nodes inserted into it."""

    def __init__(self, index: int, local_pose: np.ndarray, grid: ProbabilityGrid) -> None:
        self.index = index
        self.local_pose = np.asarray(local_pose, dtype=np.float64)
        self.grid = grid
        self.node_ids: list[int] = []
        self.finished = False
        self.pyramid: np.ndarray | None = None
        self.pad = 0
        self.n_pulses = 0
        self.n_samples = 0

    def sample(self, ratio: float) -> bool:
        """Cartographer's ``FixedRatioSampler::Pulse``: True for a fraction ``ratio`` of the
        calls (deterministic, evenly spread), the loop-closure sampling per submap."""
        self.n_pulses += 1
        if self.n_samples < ratio * self.n_pulses:
            self.n_samples += 1
            return True
        return False

    def finish(self, levels: int) -> None:
        """Crop the grid and precompute the loop-closure pyramid."""
        self.finished = True
        self.grid.crop()
        self.pyramid, self.pad = precompute_pyramid(self.grid.probability(), levels,
                                                    self.grid.p_min)


@nb.njit(cache=True)
def _render(acc, seen, origin_x, origin_y, res, lo, known, g_ox, g_oy, g_res,
            pose):  # pragma: no cover
    """Add submap log-odds ``lo`` (grid frame, origin ``g_o*``) placed by ``pose`` (3,) (grid
    frame -> map frame) into ``acc`` by nearest-neighbour lookup of every output cell centre."""
    ny, nx = acc.shape
    sy, sx = lo.shape
    c = math.cos(pose[2])
    s = math.sin(pose[2])
    # bounding box of the submap corners in the output grid
    xs = np.array([g_ox, g_ox + sx * g_res, g_ox, g_ox + sx * g_res])
    ys = np.array([g_oy, g_oy, g_oy + sy * g_res, g_oy + sy * g_res])
    wx = pose[0] + c * xs - s * ys
    wy = pose[1] + s * xs + c * ys
    c0 = max(0, int(math.floor((wx.min() - origin_x) / res)))
    c1 = min(nx, int(math.ceil((wx.max() - origin_x) / res)) + 1)
    r0 = max(0, int(math.floor((wy.min() - origin_y) / res)))
    r1 = min(ny, int(math.ceil((wy.max() - origin_y) / res)) + 1)
    for r in range(r0, r1):
        y = origin_y + (r + 0.5) * res - pose[1]
        for q in range(c0, c1):
            x = origin_x + (q + 0.5) * res - pose[0]
            gx = c * x + s * y
            gy = -s * x + c * y
            gc = int(math.floor((gx - g_ox) / g_res))
            gr = int(math.floor((gy - g_oy) / g_res))
            if gr < 0 or gc < 0 or gr >= sy or gc >= sx:
                continue
            if known[gr, gc]:
                acc[r, q] += lo[gr, gc]
                seen[r, q] = True


def render_submaps(spec: GridSpec, submaps: list[Submap], global_poses: list[np.ndarray]
                   ) -> tuple[np.ndarray, np.ndarray]:
    """Summed log-odds ``(ny, nx)`` float32 and known mask of submaps at their global poses.

    ``global_poses[k]`` is submap ``k``'s pose in the map frame; its grid lives in the local
    frame, so the grid -> map transform is ``global ⊕ ⊖local``.
    """
    from eeslam.geometry import se2_compose, se2_inverse

    acc = np.zeros(spec.shape, dtype=np.float32)
    seen = np.zeros(spec.shape, dtype=np.bool_)
    for sm, gp in zip(submaps, global_poses):
        t = se2_compose(gp, se2_inverse(sm.local_pose))
        g = sm.grid
        _render(acc, seen, spec.origin_x_m, spec.origin_y_m, spec.resolution_m, g.log_odds,
                g.known, float(g.origin_xy[0]), float(g.origin_xy[1]), g.resolution_m, t)
    return acc, seen


def to_ros(log_odds: np.ndarray, known: np.ndarray, occupied_threshold: float,
           free_threshold: float) -> np.ndarray:
    """ROS int8 grid: 100 where ``p > occupied_threshold``, 0 where ``p < free_threshold``,
    -1 elsewhere (unknown or undecided), as map_server's trinary mode. Compared in log-odds
    (monotonic in ``p``), so no ``exp`` over the grid."""
    l_occ = logit(occupied_threshold)
    l_free = logit(free_threshold)
    out = np.full(log_odds.shape, -1, dtype=np.int8)
    out[known & (log_odds > l_occ)] = 100
    out[known & (log_odds < l_free)] = 0
    return out


class SubmapRenderer:
    """Incremental map rendering: the finished submaps' sum is kept and extended as submaps
    finish; it is rebuilt only after :meth:`invalidate` (a pose-graph solve moved them). The
    active submaps are added on top at every :meth:`render`."""

    def __init__(self, spec: GridSpec, thresholds: tuple[float, float]) -> None:
        self.spec = spec
        self.thresholds = thresholds
        self.invalidate()

    def invalidate(self) -> None:
        self.acc = np.zeros(self.spec.shape, dtype=np.float32)
        self.seen = np.zeros(self.spec.shape, dtype=np.bool_)
        self.included: set[int] = set()

    def render(self, finished: list[Submap], active: list[Submap],
               global_pose: Callable[[Submap], np.ndarray]) -> np.ndarray:
        """ROS grid of every submap at ``global_pose(submap)`` (map frame)."""
        new = [s for s in finished if s.index not in self.included]
        if new:
            a, k = render_submaps(self.spec, new, [global_pose(s) for s in new])
            self.acc += a
            self.seen |= k
            self.included.update(s.index for s in new)
        a, k = render_submaps(self.spec, active, [global_pose(s) for s in active])
        return to_ros(self.acc + a, self.seen | k, *self.thresholds)
