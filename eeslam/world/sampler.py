"""Training worlds drawn per episode: the paper's training world or a new generated floor plan.

A policy trained in one world learns that world (issue #17: the shipped DDPG stalled in 8 of 8
episodes of its own training world from random starts). :class:`PlanSampler` gives every
training episode its world: the fixed world (Env-2, as the paper trains) with probability
``fixed_share``, otherwise a generated plan (:func:`~eeslam.world.generate.generated_world`)
of an area uniform in ``area_m2`` and a layout seed below :data:`TRAIN_SEED_LIMIT`. Validation
plans use seeds at or above it, so no validation plan is ever a training plan. The draw uses the
env's own generator, so a run is deterministic per seed and resumes exactly.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from eeslam.errors import EeslamInputError
from eeslam.world.base import World
from eeslam.world.generate import AREA_RANGE_M2, generated_world

TRAIN_SEED_LIMIT = 2**30
"""Generated training plans use layout seeds below this; validation plans at or above it."""


@dataclass(frozen=True)
class PlanSampler:
    """``draw(rng)``: the world of the next training episode."""

    fixed: World | None
    fixed_share: float = 0.5
    area_m2: tuple[float, float] = AREA_RANGE_M2
    generator: dict[str, Any] = field(default_factory=dict)
    """keyword arguments of :func:`generated_world` besides ``area_m2`` and ``seed``"""

    def __post_init__(self) -> None:
        if not 0.0 <= self.fixed_share <= 1.0:
            raise EeslamInputError(None, "agent.train.worlds.fixed_share",
                                   f"{self.fixed_share} is not in [0, 1]")
        lo, hi = self.area_m2
        if not AREA_RANGE_M2[0] <= lo <= hi <= AREA_RANGE_M2[1]:
            raise EeslamInputError(None, "agent.train.worlds.area_m2",
                                   f"[{lo}, {hi}] is not an interval inside {list(AREA_RANGE_M2)}")
        if self.fixed is None and self.fixed_share > 0.0:
            raise EeslamInputError(None, "agent.train.worlds.fixed_share",
                                   "> 0 needs a fixed world")

    def draw(self, rng: np.random.Generator) -> World:
        """The fixed world or a generated plan (always two draws from ``rng``, then a seed)."""
        pick_fixed = rng.random() < self.fixed_share
        area = round(float(rng.uniform(*self.area_m2)), 1)
        seed = int(rng.integers(0, TRAIN_SEED_LIMIT))
        if pick_fixed and self.fixed is not None:
            return self.fixed
        return generated_world(area_m2=area, seed=seed, **self.generator)


def plan_sampler(node: dict[str, Any] | None, fixed: World) -> PlanSampler | None:
    """``agent.train.worlds`` (``null``: every episode in ``fixed``) as a :class:`PlanSampler`."""
    if node is None:
        return None
    known = {"fixed_share", "area_m2", "generator"}
    bad = sorted(set(node) - known)
    if bad:
        raise EeslamInputError(None, f"agent.train.worlds.{bad[0]}",
                               f"unknown option (known: {', '.join(sorted(known))})")
    area = node.get("area_m2", list(AREA_RANGE_M2))
    if not isinstance(area, (list, tuple)) or len(area) != 2:
        raise EeslamInputError(None, "agent.train.worlds.area_m2", f"{area!r} is not [min, max]")
    return PlanSampler(fixed, float(node.get("fixed_share", 0.5)),
                       (float(area[0]), float(area[1])), dict(node.get("generator") or {}))
