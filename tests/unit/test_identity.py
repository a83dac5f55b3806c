"""A run's identity is its resolved settings: stable keys, named differences, YAML round trip."""

from __future__ import annotations

import hashlib
from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from eeslam.identity import (
    describe_diff,
    settings_diff,
    settings_key,
    settings_of,
    stored_settings,
    variant_name,
)

CONF = Path(__file__).resolve().parents[2] / "eeslam" / "conf"


def _cfg(*overrides: str):
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        return compose("config", overrides=list(overrides))


def test_key_is_stable_and_order_free() -> None:
    a = {"x": 1, "y": {"b": 0.1, "a": [1, 2]}}
    b = {"y": {"a": [1, 2], "b": 0.1}, "x": 1}
    canonical = b'{"x":1,"y":{"a":[1,2],"b":0.1}}'  # sorted keys, no spaces: keys never drift
    assert settings_key(a) == settings_key(b) == hashlib.sha256(canonical).hexdigest()[:10]
    assert settings_key({**a, "x": 2}) != settings_key(a)


def test_diff_names_every_differing_dotted_key() -> None:
    stored = {"agent": {"lr": 1e-3, "n": 2}, "seed": 0, "gone": 1}
    asked = {"agent": {"lr": 0.5, "n": 2}, "seed": 0, "new": True}
    assert settings_diff(stored, asked) == ["agent.lr", "gone", "new"]
    assert describe_diff([f"k{i}" for i in range(8)], limit=2) == "k0, k1 (and 6 more)"


def test_presentation_keys_do_not_change_identity() -> None:
    base = settings_of(_cfg("method=FD"))
    assert settings_of(_cfg("method=FD", "progress=false", "figure=false", "force=true",
                            "results_root=/elsewhere", "experiment_name=x")) == base
    assert settings_of(_cfg("method=FD", "agent.potential_scale=5")) != base
    assert "hydra" not in base


@pytest.mark.parametrize("method", ["MC", "FD", "DDS", "Ours"])
def test_stored_config_reads_back_to_the_same_settings(tmp_path: Path, method: str) -> None:
    """What a run writes (config.yaml) must compare equal to what is asked, or nothing would
    ever be skipped (floats like 1e-05, nulls, lists, inf survive the round trip)."""
    cfg = _cfg("+experiment=paper", f"method={method}", "env=env3", "seed=2")
    path = tmp_path / "config.yaml"
    path.write_text(OmegaConf.to_yaml(cfg, resolve=True))
    assert stored_settings(path) == settings_of(cfg)


def test_variant_name_ignores_the_seed_and_keeps_a_readable_label() -> None:
    s0 = settings_of(_cfg("method=FD", "seed=0"))
    s1 = settings_of(_cfg("method=FD", "seed=1"))
    assert variant_name(s0) == variant_name(s1) and len(variant_name(s0)) == 10
    named = variant_name(s0, "env.path=../a/b.yaml")
    assert named.startswith("env.path=.._a_b.yaml,") and "/" not in named


def test_unreadable_config_is_unknown_settings(tmp_path: Path) -> None:
    bad = tmp_path / "config.yaml"
    bad.write_bytes(b"\xff\xfe: [")
    assert stored_settings(bad) is None and stored_settings(tmp_path / "none.yaml") is None
    code = tmp_path / "code.yaml"
    code.write_text("x: !!python/object/apply:os.system ['echo hacked']\n")
    assert stored_settings(code) is None  # safe_load refuses tags; nothing runs
