"""``eeslam.bench.train.run`` writes its JSON with the promised keys (slow: builds Env-2)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest


@pytest.mark.slow
def test_bench_train_writes_json(tmp_path: Path) -> None:
    from eeslam.bench.train import run

    out = tmp_path / "train.json"
    r = run(out=out, env_steps=400, reference_env_steps=300, env_seconds=0.5, repeats=2)
    assert json.loads(out.read_text()) == json.loads(json.dumps(r))
    for agent in ("ddpg_bee", "d3qn_dopt"):
        for key in ("train_steps_per_s", "reference_steps_per_s", "env_only_steps_per_s",
                    "speedup_vs_reference"):
            assert r[agent][key] > 0, (agent, key)
        runs = r[agent]["runs_steps_per_s"]
        assert all(len(v) == 2 for v in runs.values())        # every round kept
        assert min(runs["worker"]) <= r[agent]["train_steps_per_s_worker_collector"] \
            <= max(runs["worker"])
