"""The growable submap grid: amortised growth keeps the cells and their values."""

from __future__ import annotations

import numpy as np

from eeslam.slam import probability_grid
from eeslam.slam.probability_grid import ProbabilityGrid


def _rays(rng: np.random.Generator, centre: np.ndarray, n: int = 60) -> np.ndarray:
    ang = rng.uniform(-np.pi, np.pi, n)
    r = rng.uniform(0.5, 3.0, n)
    return centre + np.c_[r * np.cos(ang), r * np.sin(ang)]


def test_growth_with_slack_keeps_every_cell(monkeypatch) -> None:
    rng = np.random.default_rng(4)
    path = np.c_[np.linspace(0.0, 6.0, 25), np.linspace(0.0, -4.0, 25)]
    scans = [(p, _rays(rng, p)) for p in path]
    big = ProbabilityGrid(0.05, np.array([3.0, -2.0]), 8.0, 0.7, 0.45)  # never grows
    grown: dict[float, ProbabilityGrid] = {}
    shapes: dict[float, int] = {}
    for slack in (0.0, probability_grid.GROW_SLACK_M):
        monkeypatch.setattr(probability_grid, "GROW_SLACK_M", slack)
        g = ProbabilityGrid(0.05, np.zeros(2), 0.5, 0.7, 0.45)
        seen = {g.log_odds.shape}
        for p, ends in scans:
            g.insert(p, ends, np.ones(len(ends), bool))
            seen.add(g.log_odds.shape)
        grown[slack], shapes[slack] = g, len(seen)
    for p, ends in scans:
        big.insert(p, ends, np.ones(len(ends), bool))
    for g in grown.values():  # the same world cells hold the same values
        off = np.rint((g.origin_xy - big.origin_xy) / 0.05).astype(int)
        ny, nx = g.log_odds.shape
        win = big.log_odds[off[1]:off[1] + ny, off[0]:off[0] + nx]
        np.testing.assert_allclose(g.log_odds[: win.shape[0], : win.shape[1]], win, atol=1e-6)
        assert g.known.sum() == big.known.sum()
    # the slack makes growth rare: far fewer re-allocations than without it
    assert shapes[probability_grid.GROW_SLACK_M] * 3 <= shapes[0.0]
