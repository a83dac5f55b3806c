"""Coverage route planning for the scripted manual-control (MC) reference.

From the ground-truth floor plan we choose viewpoints so that every explorable cell (free space
reachable from the start and the walls bounding it, :func:`eeslam.world.coverage.explorable_mask`)
is seen within ``view_range_m`` from at least one of them, order them as a closed tour and join
them by A* paths on the inflated map:

1. candidates: traversable cells (outside the lethal inflation, connected to the start) on a
   lattice of pitch ``candidate_spacing_m``;
2. visibility: ray marching from each candidate through the ground truth (a ray stops at, and
   includes, the first occupied cell);
3. greedy set cover (Chvátal 1979) until ``target_coverage`` of the explorable cells is seen;
4. tour: nearest neighbour from the start over A* (Dijkstra) distances, improved by 2-opt;
5. route: the concatenated shortest paths, start → viewpoints → start.

All functions are pure; the grids follow :mod:`eeslam.types` (row = y).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from baselines.planning.astar import dijkstra, path_from_parents
from eeslam.geometry import cell_to_world, in_bounds, world_to_cell
from eeslam.types import GridSpec


@dataclass(frozen=True)
class CoverageConfig:
    """Coverage-planning parameters (metres)."""

    view_range_m: float = 2.5
    n_rays: int = 360
    candidate_spacing_m: float = 0.4
    target_coverage: float = 0.995
    min_gain_cells: int = 4
    max_viewpoints: int = 200
    two_opt_rounds: int = 50
    return_to_start: bool = True   # closed tour; False: the route ends at its last viewpoint


def visible_cells(
    occupied: np.ndarray, spec: GridSpec, xy_m: np.ndarray, max_range_m: float, n_rays: int
) -> list[np.ndarray]:
    """Flat indices of the cells visible from each viewpoint (vectorised ray marching).

    Parameters
    ----------
    occupied
        Bool ``(ny, nx)`` ground-truth obstacles.
    spec
        Grid geometry.
    xy_m
        ``(M, 2)`` viewpoints (m, world frame).
    max_range_m, n_rays
        Sensor range and number of rays over 360°.

    Returns
    -------
    list of np.ndarray
        ``M`` sorted int64 arrays of flat cell indices ``row * nx + col``.
    """
    step = 0.5 * spec.resolution_m
    t = np.arange(0.0, max_range_m + step, step)
    ang = np.linspace(-np.pi, np.pi, n_rays, endpoint=False)
    dx = np.cos(ang)[:, None] * t[None, :]
    dy = np.sin(ang)[:, None] * t[None, :]
    out: list[np.ndarray] = []
    for x0, y0 in np.asarray(xy_m, dtype=np.float64):
        r, c = world_to_cell(spec, x0 + dx, y0 + dy)
        ok = in_bounds(spec, r, c)
        rc = np.where(ok, r, 0)
        cc = np.where(ok, c, 0)
        blocked = ~ok | occupied[rc, cc]
        first = np.where(blocked.any(axis=1), blocked.argmax(axis=1), t.size)
        upto = np.arange(t.size)[None, :] <= first[:, None]
        vis = upto & ok
        out.append(np.unique(rc[vis] * spec.nx + cc[vis]))
    return out


def candidate_cells(traversable: np.ndarray, spec: GridSpec, spacing_m: float) -> np.ndarray:
    """Traversable cells on a lattice of pitch ``spacing_m``: int64 ``(M, 2)`` ``(row, col)``."""
    k = max(int(round(spacing_m / spec.resolution_m)), 1)
    lattice = np.zeros(traversable.shape, dtype=bool)
    lattice[k // 2 :: k, k // 2 :: k] = True
    rows, cols = np.nonzero(lattice & traversable)
    return np.stack([rows, cols], axis=1).astype(np.int64)


def greedy_cover(
    visible: list[np.ndarray],
    targets: np.ndarray,
    target_coverage: float,
    min_gain: int,
    limit: int,
) -> list[int]:
    """Greedy set cover of the flat target indices ``targets``; returns chosen viewpoint indices.

    Stops when ``target_coverage`` of the targets are covered, when the best gain falls below
    ``min_gain`` cells, or after ``limit`` picks.
    """
    tset = np.unique(targets)
    sets = [np.searchsorted(tset, v[np.isin(v, tset)]) for v in visible]
    covered = np.zeros(tset.size, dtype=bool)
    chosen: list[int] = []
    need = target_coverage * tset.size
    for _ in range(min(limit, len(sets))):
        if covered.sum() >= need:
            break
        gains = np.array([np.count_nonzero(~covered[s]) for s in sets])
        best = int(np.argmax(gains))
        if gains[best] < min_gain:
            break
        chosen.append(best)
        covered[sets[best]] = True
    return chosen


def tour_order(dist: np.ndarray, rounds: int) -> np.ndarray:
    """Closed tour over the nodes of ``dist`` (``(N, N)``) starting and ending at node 0.

    Nearest neighbour, then 2-opt (Croes 1958) until no improving move or ``rounds`` sweeps.
    Returns the node order without the final return to 0.
    """
    n = dist.shape[0]
    order = [0]
    left = set(range(1, n))
    while left:
        last = order[-1]
        nxt = min(left, key=lambda j: dist[last, j])
        order.append(nxt)
        left.remove(nxt)
    tour = np.array(order + [0], dtype=np.int64)
    for _ in range(max(rounds, 0)):
        improved = False
        for i in range(1, n - 1):
            a, b = tour[i - 1], tour[i]
            c, d = tour[i + 1 : n], tour[i + 2 : n + 1]
            delta = dist[a, c] + dist[b, d] - dist[a, b] - dist[c, d]
            j = int(np.argmin(delta)) if delta.size else -1
            if j >= 0 and delta[j] < -1e-9:
                tour[i : i + 2 + j] = tour[i : i + 2 + j][::-1]
                improved = True
        if not improved:
            break
    return tour[:-1]


def plan_route(
    cost: np.ndarray,
    occupied: np.ndarray,
    targets_mask: np.ndarray,
    spec: GridSpec,
    start_cell: tuple[int, int],
    cfg: CoverageConfig,
) -> tuple[np.ndarray, np.ndarray, float]:
    """Coverage route from ``start_cell``: closed, or open when ``cfg.return_to_start`` is off.

    Parameters
    ----------
    cost
        A* cost grid of the inflated ground truth (``inf`` = lethal).
    occupied
        Bool ground-truth obstacles for the visibility check.
    targets_mask
        Bool cells that must be seen (the explorable set).
    spec
        Grid geometry.
    start_cell
        Traversable start ``(row, col)``.
    cfg
        Coverage parameters.

    Returns
    -------
    route_xy_m, viewpoints_xy_m, covered_fraction
        ``(K, 2)`` route points (m) start → viewpoints → start, ``(N, 2)`` viewpoints in tour
        order, and the fraction of target cells seen from them.
    """
    dist0, _ = dijkstra(cost, start_cell)
    traversable = np.isfinite(dist0)
    cand = candidate_cells(traversable, spec, cfg.candidate_spacing_m)
    cand = np.vstack([np.array([start_cell], dtype=np.int64), cand])
    cx, cy = cell_to_world(spec, cand[:, 0], cand[:, 1])
    vis = visible_cells(occupied, spec, np.stack([cx, cy], axis=1), cfg.view_range_m, cfg.n_rays)
    targets = np.flatnonzero(targets_mask.ravel())
    chosen = greedy_cover(
        vis, targets, cfg.target_coverage, cfg.min_gain_cells, cfg.max_viewpoints
    )
    seen = np.unique(np.concatenate([vis[i] for i in chosen] + [vis[0]]))
    covered = float(np.isin(targets, seen).mean()) if targets.size else 1.0
    nodes = [0] + [i for i in chosen if i != 0]
    parents = []
    dmat = np.zeros((len(nodes), len(nodes)))
    for a, i in enumerate(nodes):
        d, p = dijkstra(cost, (int(cand[i, 0]), int(cand[i, 1])))
        parents.append(p)
        dmat[a] = d[cand[nodes, 0], cand[nodes, 1]]
    # an open tour is the closed tour over distances in which returning to the start is free
    tour_dist = dmat if cfg.return_to_start else np.where(np.arange(len(nodes)) == 0, 0.0, dmat)
    order = tour_order(tour_dist, cfg.two_opt_rounds)
    legs = [np.array([start_cell], dtype=np.int64)]
    closed = list(order) + ([0] if cfg.return_to_start else [])
    for a, b in zip(closed[:-1], closed[1:]):
        goal = (int(cand[nodes[b], 0]), int(cand[nodes[b], 1]))
        leg = path_from_parents(parents[a], goal, spec.nx)
        legs.append(leg[1:])
    cells = np.vstack(legs)
    rx, ry = cell_to_world(spec, cells[:, 0], cells[:, 1])
    vp = cand[[nodes[k] for k in order]]
    vx, vy = cell_to_world(spec, vp[:, 0], vp[:, 1])
    return np.stack([rx, ry], axis=1), np.stack([vx, vy], axis=1), covered
