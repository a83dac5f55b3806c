"""Benchmark of the floor-plan generator: one new plan per training episode must take <= 50 ms.

Times :func:`eeslam.world.generate.generated_world` (layout, rasterisation, start, footprint
test) per plan, median over ``n_seeds`` seeds, at 20, 60, 100 and 150 m^2. The reference, timed
in the same run, is loading the shipped Env-3 plan (135 m^2) through
:func:`eeslam.world.load.plan_world`: the same rasteriser on a hand-written plan of about the
largest size. ``ratio_vs_reference`` is the 150 m^2 median over that reference's median; the
target is ``per_plan_ms_max <= target_ms``. Writes ``results/bench/worldgen.json`` atomically.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import numpy as np

from eeslam.atomic import atomic_write_json
from eeslam.paths import REPO_ROOT

AREAS_M2 = (20.0, 60.0, 100.0, 150.0)
TARGET_MS = 50.0


def _median_ms(fn: Any, args: list[tuple[Any, ...]]) -> float:
    fn(*args[0])  # warm-up
    times = []
    for a in args:
        t0 = time.perf_counter()
        fn(*a)
        times.append(time.perf_counter() - t0)
    return float(1e3 * np.median(times))


def run(n_seeds: int = 20, out_path: Path | None = None) -> dict[str, Any]:
    """Measure, write the JSON and return it."""
    from eeslam.world.generate import generated_world
    from eeslam.world.load import plan_world

    per_area = {
        f"{a:g}": round(_median_ms(generated_world, [(a, s) for s in range(n_seeds)]), 3)
        for a in AREAS_M2
    }
    ref = _median_ms(plan_world, [("env3",)] * max(3, n_seeds // 4))
    worst = max(per_area.values())
    result: dict[str, Any] = {
        "area": "worldgen",
        "per_plan_ms_by_area_m2": per_area,
        "per_plan_ms_max": worst,
        "target_ms": TARGET_MS,
        "meets_target": worst <= TARGET_MS,
        "reference_ms": round(ref, 3),
        "ratio_vs_reference": round(per_area["150"] / ref, 4),
        "ratio_definition": "generate one 150 m^2 plan / load the shipped Env-3 plan (same run)",
        "reference": "eeslam.world.load.plan_world('env3'): rasterise + start check",
        "n_seeds": n_seeds,
    }
    atomic_write_json(out_path or REPO_ROOT / "results" / "bench" / "worldgen.json", result)
    return result
