"""Benchmark of the FD planning hot paths: frontier search and A* per call, in Env-3.

A partially explored SLAM map of Env-3 is synthesised from the ground truth (cells seen from
the start and two more viewpoints are known, the rest unknown). Timed per call (median of
``repeats``):

* ``frontier_search``: :func:`baselines.planning.frontier.find_frontiers` (connected-component
  labelling) against a plain-Python queue BFS written the way explore_lite's
  ``frontier_search.cpp`` walks the map;
* ``astar``: the numba heap A* of :mod:`baselines.planning.astar` against a plain-Python
  ``heapq`` A* with the same costs and moves, from the robot to the best frontier.

``ratio_vs_reference`` is our time over the reference's (below 1 = faster); both
implementations must agree (same frontiers, same path cost) or the bench raises.
Writes ``results/bench/planning.json`` atomically and returns the dict.
"""

from __future__ import annotations

import heapq
import math
import time
from collections import deque
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from omegaconf import OmegaConf

from eeslam.atomic import atomic_write_json
from eeslam.paths import CONF_DIR, REPO_ROOT
from eeslam.types import FREE, OCCUPIED, UNKNOWN, GridSpec
from eeslam.world.base import World


def _env3() -> World:
    from eeslam.factory import build_world

    return build_world(OmegaConf.load(CONF_DIR / "env" / "env3.yaml"))


def partial_map(world: World, n_views: int = 3, range_m: float = 3.5) -> np.ndarray:
    """A plausible mid-exploration SLAM map (int8 ROS values) of ``world``."""
    from baselines.mc.coverage import visible_cells  # the bench may use the baselines

    free = ~world.occupied
    rows, cols = np.nonzero(free)
    rng = np.random.default_rng(0)
    views = [np.array([world.start.x_m, world.start.y_m])]
    near = np.flatnonzero(np.hypot(cols * world.spec.resolution_m + world.spec.origin_x_m
                                   - world.start.x_m,
                                   rows * world.spec.resolution_m + world.spec.origin_y_m
                                   - world.start.y_m) < 3.0)
    for k in rng.choice(near, size=n_views - 1, replace=False):
        views.append(np.array([cols[k] * world.spec.resolution_m + world.spec.origin_x_m,
                               rows[k] * world.spec.resolution_m + world.spec.origin_y_m]))
    seen = np.unique(np.concatenate(visible_cells(world.occupied, world.spec, np.array(views),
                                                  range_m, 360)))
    occ = np.full(world.spec.shape, UNKNOWN, dtype=np.int8).ravel()
    occ[seen] = np.where(world.occupied.ravel()[seen], OCCUPIED, FREE)
    return occ.reshape(world.spec.shape)


def reference_frontiers(occ: np.ndarray, start: tuple[int, int], min_cells: int) -> list[int]:
    """Plain-Python explore_lite BFS; returns the sizes of the frontiers found (sorted)."""
    ny, nx = occ.shape
    visited = np.zeros(occ.shape, dtype=bool)
    flagged = np.zeros(occ.shape, dtype=bool)
    n4 = ((1, 0), (-1, 0), (0, 1), (0, -1))
    n8 = n4 + ((1, 1), (1, -1), (-1, 1), (-1, -1))

    def is_frontier(r: int, c: int) -> bool:
        if occ[r, c] != UNKNOWN or flagged[r, c]:
            return False
        return any(0 <= r + a < ny and 0 <= c + b < nx and occ[r + a, c + b] == FREE
                   for a, b in n4)

    sizes: list[int] = []
    queue = deque([start])
    visited[start] = True
    while queue:
        r, c = queue.popleft()
        for a, b in n4:
            rr, cc = r + a, c + b
            if not (0 <= rr < ny and 0 <= cc < nx):
                continue
            if occ[rr, cc] == FREE and not visited[rr, cc]:
                visited[rr, cc] = True
                queue.append((rr, cc))
            elif is_frontier(rr, cc):
                flagged[rr, cc] = True
                size, fq = 0, deque([(rr, cc)])
                while fq:
                    fr, fc = fq.popleft()
                    size += 1
                    for d, e in n8:
                        ar, ac = fr + d, fc + e
                        if 0 <= ar < ny and 0 <= ac < nx and is_frontier(ar, ac):
                            flagged[ar, ac] = True
                            fq.append((ar, ac))
                if size >= min_cells:
                    sizes.append(size)
    return sorted(sizes)


def reference_astar(cost: np.ndarray, start: tuple[int, int], goal: tuple[int, int]) -> float:
    """Plain-Python ``heapq`` A* with the moves and costs of ``baselines.planning.astar.astar``."""
    ny, nx = cost.shape
    moves = [(1, 0, 1.0), (-1, 0, 1.0), (0, 1, 1.0), (0, -1, 1.0), (1, 1, math.sqrt(2)),
             (1, -1, math.sqrt(2)), (-1, 1, math.sqrt(2)), (-1, -1, math.sqrt(2))]
    finite = np.isfinite(cost)
    hmin = float(cost[finite].min())

    def h(r: int, c: int) -> float:
        dr, dc = abs(r - goal[0]), abs(c - goal[1])
        return hmin * (max(dr, dc) + (math.sqrt(2) - 1.0) * min(dr, dc))

    g = {start: 0.0}
    heap = [(h(*start), start)]
    closed: set[tuple[int, int]] = set()
    while heap:
        _, u = heapq.heappop(heap)
        if u in closed:
            continue
        closed.add(u)
        if u == goal:
            return g[u]
        r, c = u
        for dr, dc, step in moves:
            rr, cc = r + dr, c + dc
            if not (0 <= rr < ny and 0 <= cc < nx) or not finite[rr, cc]:
                continue
            if dr and dc and not (finite[rr, c] and finite[r, cc]):
                continue
            ng = g[u] + step * 0.5 * (cost[r, c] + cost[rr, cc])
            if ng < g.get((rr, cc), math.inf):
                g[(rr, cc)] = ng
                heapq.heappush(heap, (ng + h(rr, cc), (rr, cc)))
    return math.inf


def _median_s(fn: Callable[[], Any], repeats: int) -> tuple[float, Any]:
    out = fn()  # warm-up (numba compilation, caches)
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times)), out




def run(repeats: int = 5, out_path: Path | None = None) -> dict[str, Any]:
    """Measure, compare with the plain-Python references, write the JSON and return it."""
    from baselines.planning.astar import astar
    from baselines.planning.costmap import CostmapConfig, cost_grid, known_free, nearest_cell
    from baselines.planning.frontier import find_frontiers
    from eeslam.geometry import world_to_cell

    world = _env3()
    spec: GridSpec = world.spec
    occ = partial_map(world)
    xy = (world.start.x_m, world.start.y_m)
    r, c = world_to_cell(spec, np.array([xy[0]]), np.array([xy[1]]))
    start_free = nearest_cell(known_free(occ), int(r[0]), int(c[0]))
    assert start_free is not None
    min_cells = int(math.ceil(0.75 / spec.resolution_m - 1e-9))
    t_fs, fronts = _median_s(lambda: find_frontiers(occ, spec, xy), repeats)
    t_fs_ref, ref_sizes = _median_s(lambda: reference_frontiers(occ, start_free, min_cells),
                                    max(1, repeats // 2))
    if sorted(f.size for f in fronts) != ref_sizes:
        ours_sizes = sorted(f.size for f in fronts)
        raise RuntimeError(f"frontier sizes differ: {ours_sizes} vs {ref_sizes}")
    cost = cost_grid(occ, spec.resolution_m, CostmapConfig(lethal_radius_m=0.2))
    s_cell = nearest_cell(np.isfinite(cost), int(r[0]), int(c[0]))
    assert s_cell is not None and fronts
    far = max(fronts, key=lambda f: f.min_distance_m)
    gr, gc = world_to_cell(spec, np.array([far.nearest_xy_m[0]]), np.array([far.nearest_xy_m[1]]))
    g_cell = nearest_cell(np.isfinite(cost), int(gr[0]), int(gc[0]))
    assert g_cell is not None
    t_as, (path, length) = _median_s(lambda: astar(cost, s_cell, g_cell), repeats)
    t_as_ref, ref_len = _median_s(lambda: reference_astar(cost, s_cell, g_cell),
                                  max(1, repeats // 2))
    if not math.isclose(length, ref_len, rel_tol=1e-9):
        raise RuntimeError(f"A* costs differ: {length} vs {ref_len}")
    ours, ref = t_fs + t_as, t_fs_ref + t_as_ref
    result: dict[str, Any] = {
        "area": "planning",
        "world": world.name,
        "grid_shape": list(spec.shape),
        "known_fraction": round(float((occ != UNKNOWN).mean()), 4),
        "n_frontiers": len(fronts),
        "frontier_search_ms": round(1e3 * t_fs, 3),
        "frontier_search_reference_ms": round(1e3 * t_fs_ref, 3),
        "astar_ms": round(1e3 * t_as, 3),
        "astar_reference_ms": round(1e3 * t_as_ref, 3),
        "astar_path_cells": int(path.shape[0]),
        "astar_cost_cells": round(float(length), 4),
        "per_call_ms": round(1e3 * ours, 3),
        "reference_per_call_ms": round(1e3 * ref, 3),
        "ratio_vs_reference": round(ours / ref, 5),
        "ratio_definition": "our time / plain-Python reference time (frontier search + A*)",
        "reference": "plain-Python explore_lite BFS + heapq A*, same map, same run",
        "repeats": repeats,
    }
    atomic_write_json(out_path or REPO_ROOT / "results" / "bench" / "planning.json", result)
    return result
