"""Property tests of issue #20's validation: random values at the config entry, random tokens in
laser logs and random floats in YAML give a result or one EeslamInputError line — nothing else."""

from __future__ import annotations

import math
import tempfile
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from eeslam.config_rules import GROUP_RULES, check_groups
from eeslam.datasets.carmen import read_carmen_log
from eeslam.errors import EeslamInputError
from eeslam.run_settings import RULES, check_run_settings
from eeslam.world.yaml12 import safe_load

FUZZ = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])

values = st.one_of(st.none(), st.booleans(), st.integers(-(10**20), 10**20),
                   st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=8))


def _nested(key: str, value: object) -> dict:
    out: dict = {}
    node = out
    *head, last = key.split(".")
    for part in head:
        node = node.setdefault(part, {})
    node[last] = value
    return out


@FUZZ
@given(rule=st.sampled_from(RULES + GROUP_RULES), value=values)
def test_any_value_of_any_key_passes_or_is_one_line_naming_the_key(rule, value) -> None:
    try:
        check_run_settings(_nested(rule.key, value))
    except EeslamInputError as exc:
        assert exc.field == rule.key and "\n" not in str(exc) and "allowed" in str(exc)
        return
    # accepted: the value has the rule's type and lies in its range
    if value is None:
        assert rule.nullable
        return
    assert rule.kind in ("bool", "str") or (not isinstance(value, bool | str))
    if rule.kind in ("int", "float"):
        assert math.isfinite(float(value)) and rule.low <= float(value) <= rule.high


@FUZZ
@given(key=st.sampled_from([r.key for r in GROUP_RULES]),
       value=st.sampled_from([math.nan, math.inf, -math.inf]))
def test_non_finite_numbers_are_refused_anywhere(key, value) -> None:
    try:
        check_groups(_nested(key, value))
    except EeslamInputError as exc:
        assert exc.field == key
    else:
        raise AssertionError(f"{key}={value} accepted")


def _line(i: int, n: int = 8) -> list[str]:
    t = f"{100 + i}.0"
    return ["FLASER", str(n), *["2.0"] * n, f"{0.1 * i}", "0", "0", f"{0.1 * i}", "0", "0",
            t, "host", t]


tokens = st.one_of(st.sampled_from(["nan", "inf", "-inf", "", "1e400", "2.5", "-3", "x", "0"]),
                   st.floats(allow_nan=True, allow_infinity=True).map(repr),
                   st.text(max_size=4).filter(lambda s: "\n" not in s and "\r" not in s))


@FUZZ
@given(edits=st.lists(st.tuples(st.integers(0, 9), st.integers(1, 18), tokens), max_size=6))
def test_skip_bad_lines_skips_exactly_the_lines_that_fail(edits) -> None:
    lines = [_line(i) for i in range(10)]
    for i, field, tok in edits:
        lines[i][field] = tok
    text = "\n".join(" ".join(t for t in ln) for ln in lines) + "\n"
    good = 0
    with tempfile.TemporaryDirectory() as d:
        for i, ln in enumerate(lines):  # each line alone: does it parse?
            one = Path(d) / f"l{i}.log"
            one.write_text(" ".join(ln) + "\n")
            try:
                good += read_carmen_log(one).records[0].scan.ranges_m.size == 8
            except EeslamInputError as exc:
                assert "line 1" in str(exc) and "\n" not in str(exc)
        log = Path(d) / "all.log"
        log.write_text(text)
        try:
            out = read_carmen_log(log, skip_bad_lines=True)
        except EeslamInputError:
            assert good == 0
            return
        # an edit never makes another valid beam count, so exactly the failing lines go
        assert len(out.records) == good and out.skipped_lines == 10 - good


@FUZZ
@given(x=st.floats(allow_nan=False, allow_infinity=False))
def test_yaml_floats_read_as_the_numbers_they_are(x: float) -> None:
    assert safe_load(f"a: {x!r}")["a"] == x
    assert safe_load(f"a: {x:e}")["a"] == float(f"{x:e}")
