"""A run's top-level settings are checked where they enter: one line naming key and value."""

from __future__ import annotations

import pytest

from eeslam.errors import EeslamInputError
from eeslam.run_settings import check_run_settings


@pytest.mark.parametrize("key,value,needle", [
    ("seed", 1.5, "an integer in [0, 4.29497e+09]"),
    ("seed", "abc", "got 'abc'"),
    ("seed", -1, "seed"),
    ("seed", True, "an integer"),
    ("max_steps", -5, "[1, 1e+07]"),
    ("max_steps", 0, "max_steps"),
    ("map_done_threshold", 2, "(0, 1] or null"),
    ("map_done_threshold", 0.0, "(0, 1]"),
    ("map_done_threshold", float("nan"), "map_done_threshold"),
    ("torch_threads", 0, "torch_threads"),
    ("progress", "yes", "true or false"),
    ("experiment_name", "../x", "a name"),
])
def test_bad_values_are_named(key: str, value: object, needle: str) -> None:
    with pytest.raises(EeslamInputError) as exc:
        check_run_settings({key: value})
    assert exc.value.field == key and needle in str(exc.value)
    assert "\n" not in str(exc.value)


@pytest.mark.parametrize("cfg", [
    {"seed": 0, "max_steps": 9000, "map_done_threshold": None, "torch_threads": 1},
    {"seed": 2**31, "map_done_threshold": 1.0, "progress": False, "experiment_name": "paper"},
    {},
])
def test_legitimate_values_pass(cfg: dict) -> None:
    check_run_settings(cfg)


def test_cli_refuses_a_fractional_seed(tmp_path) -> None:
    import subprocess
    import sys

    proc = subprocess.run([sys.executable, "-m", "eeslam.cli.run", "seed=1.5", "progress=false",
                           f"hydra.run.dir={tmp_path}"], capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 2 and "seed: got 1.5" in proc.stderr
    assert "Traceback" not in proc.stderr


@pytest.mark.parametrize("argv,needle", [
    (["method=ours"],
     "Could not find 'method/ours' (available: DDS, FD, MC, Ours, OursGoal, none)"),
    (["-m", "env=env1,nope"], "Could not find 'env/nope'"),
    (["nosuchkey=3"], "Could not override 'nosuchkey'"),
    (["seed=["], "no viable alternative"),
])
def test_composition_errors_are_one_line(argv: list[str], needle: str) -> None:
    from eeslam.cli.compose_check import composition_error
    from eeslam.paths import CONF_DIR

    error = composition_error(CONF_DIR, "config", argv)
    assert error is not None and needle in error and "\n" not in error
    assert composition_error(CONF_DIR, "config", ["-m", "env=env1,env2",
                                                            "method=FD,MC"]) is None
