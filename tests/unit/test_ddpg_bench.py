"""``eeslam.bench.train.run`` writes its JSON with the promised keys (slow: builds Env-2)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest


@pytest.mark.slow
def test_bench_train_writes_json(tmp_path: Path) -> None:
    from eeslam.bench.train import run

    out = tmp_path / "train.json"
    r = run(out=out, n_updates=10, env_seconds=0.5, train_env_steps=200)
    on_disk = json.loads(out.read_text())
    assert on_disk == r
    for key in ("env_steps_per_s", "updates_per_s", "train_steps_per_s",
                "train_steps_per_s_shipped", "ratio_vs_reference"):
        assert r[key] > 0, key
    assert r["train_updates"] > 0
