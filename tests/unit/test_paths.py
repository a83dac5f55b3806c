"""``pkg://eeslam/…`` names package data; everything else is a plain path."""

from __future__ import annotations

import doctest
from pathlib import Path

import pytest

import eeslam.paths
from eeslam.errors import EeslamInputError
from eeslam.paths import CHECKPOINTS_DIR, PACKAGE_DIR, resolve_path


def test_package_paths_resolve_inside_the_package() -> None:
    assert resolve_path("pkg://eeslam/conf/config.yaml") == PACKAGE_DIR / "conf" / "config.yaml"
    assert resolve_path("pkg://eeslam/checkpoints/ddpg_bee") == CHECKPOINTS_DIR / "ddpg_bee"
    assert resolve_path("results/x/policy.pt") == Path("results/x/policy.pt")  # from the cwd
    assert resolve_path(Path("/abs/p.pt")) == Path("/abs/p.pt")
    assert doctest.testmod(eeslam.paths).failed == 0


@pytest.mark.parametrize("bad", ["pkg://numpy/x.pt", "pkg://eeslam/../setup.py", "pkg://x"])
def test_other_package_paths_are_input_errors(bad: str) -> None:
    with pytest.raises(EeslamInputError) as err:
        resolve_path(bad, "checkpoint")
    assert err.value.field == "checkpoint" and err.value.path == bad


def test_a_policy_with_a_bad_package_path_names_the_field() -> None:
    from eeslam.agents.policy import DdpgPolicy

    with pytest.raises(EeslamInputError, match="checkpoint: package paths must start"):
        DdpgPolicy(checkpoint="pkg://baselines/d3qn/policy.pt")
