"""Readers for 2-D laser logs: CARMEN text logs and the JSON scan dumps of ``intel_lab/``.

CARMEN lines understood (Thrun/Montemerlo CARMEN log format):

* ``FLASER n r_1..r_n x y theta odom_x odom_y odom_theta ipc_ts host logger_ts``
  (``n + 11`` fields). The odometry pose is ``odom_*``.
* ``ROBOTLASER1 type start_angle fov angular_res max_range accuracy remission_mode n r_1..r_n
  m e_1..e_m laser_x laser_y laser_theta robot_x robot_y robot_theta tv rv fwd side turn ipc_ts
  host logger_ts`` (``n + m + 24`` fields). The odometry pose is ``robot_*``.
* ``ODOM x y theta tv rv accel ipc_ts host logger_ts`` (10 fields), kept as a separate stream.

Other message types (``NEFF``, ``PARAM``, comments ``#``) are ignored. FLASER carries no beam
geometry: we use the CARMEN convention of a 180° front field of view starting at −90° with
``pi / n`` spacing for even ``n`` (180 → 1°, 360 → 0.5°) and ``pi / (n - 1)`` for odd ``n``
(181, 361: both ends included); callers can override it. Readings ``>= no_return_m`` (default
80 m; SICK LMS returns 81.83 m for "no echo") are stored as ``+inf``.

Bad lines (wrong field count, a non-numeric or non-finite value, a beam count that is not a
positive integer or differs from the first good laser line's) raise
:class:`~eeslam.errors.EeslamInputError` naming the file and ``"line N"`` (1-based) unless
``skip_bad_lines`` is set, in which case exactly the bad lines are skipped and counted: the beam
count is then the one most good lines have (a bad first line cannot set it).
"""

from __future__ import annotations

import json
import logging
import math
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from eeslam.datasets.text import token_lines
from eeslam.errors import EeslamInputError
from eeslam.types import Pose2D, Scan

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class LaserRecord:
    """One laser scan with the odometry pose (odometry frame) the logger attached to it."""

    t_s: float
    scan: Scan
    odom_pose: Pose2D


@dataclass(frozen=True)
class LaserLog:
    """A whole log: laser records in time order, the separate ODOM stream and skip counts."""

    path: str
    records: tuple[LaserRecord, ...]
    odom_t_s: np.ndarray
    odom_poses: np.ndarray
    skipped_lines: int

    @property
    def duration_s(self) -> float:
        """Time between the first and last laser record (s)."""
        return 0.0 if not self.records else self.records[-1].t_s - self.records[0].t_s

    def odom_array(self) -> np.ndarray:
        """Odometry poses of the laser records, float64 ``(T, 3)``."""
        return np.array([r.odom_pose.as_array() for r in self.records], dtype=np.float64)


def default_fov(n_beams: int) -> tuple[float, float]:
    """``(angle_min_rad, angle_increment_rad)`` of an n-beam 180° CARMEN front laser."""
    inc = math.pi / (n_beams - 1) if n_beams % 2 == 1 else math.pi / n_beams
    return -math.pi / 2.0, inc


def _floats(path: str, lineno: int, tokens: list[str]) -> np.ndarray:
    try:
        return np.array([float(t) for t in tokens], dtype=np.float64)
    except ValueError as exc:
        raise EeslamInputError(path, f"line {lineno}", f"non-numeric value ({exc})") from None


#: Most beams (or remission values) one laser line may declare.
MAX_BEAMS = 100_000


def _count(path: str, lineno: int, token: str, what: str, low: int = 1) -> int:
    """A count field: an integer in ``[low, MAX_BEAMS]`` (``nan``, ``inf``, ``2.5`` refused)."""
    value = _floats(path, lineno, [token])[0]
    if not math.isfinite(value) or value != int(value) or not low <= value <= MAX_BEAMS:
        raise EeslamInputError(path, f"line {lineno}", f"bad {what} {token!r:.40}; allowed: "
                               f"an integer in [{low}, {MAX_BEAMS}]")
    return int(value)


def _check_finite(path: str, lineno: int, values: np.ndarray) -> None:
    if not np.all(np.isfinite(values)):
        raise EeslamInputError(path, f"line {lineno}", "non-finite value (nan/inf)")


def _make_scan(
    ranges: np.ndarray, angle_min: float, inc: float, no_return_m: float, stamp: float,
    range_max_m: float | None = None,
) -> Scan:
    r = ranges.copy()
    r[(r >= no_return_m) | (r <= 0.0)] = np.inf
    rmax = no_return_m if range_max_m is None else min(range_max_m, no_return_m)
    return Scan(ranges_m=r, angle_min_rad=angle_min, angle_increment_rad=inc, range_min_m=0.0,
                range_max_m=rmax, stamp_s=stamp)


@dataclass
class _State:
    path: str
    no_return_m: float
    fov: tuple[float, float] | None
    n_beams: int | None = None


def _parse_flaser(st: _State, lineno: int, tok: list[str]) -> LaserRecord:
    if len(tok) < 2:
        raise EeslamInputError(st.path, f"line {lineno}", "FLASER line without beam count")
    n = _count(st.path, lineno, tok[1], "beam count")
    if len(tok) != n + 11:
        raise EeslamInputError(st.path, f"line {lineno}",
                               f"FLASER with {n} beams needs {n + 11} fields, got {len(tok)}")
    vals = _floats(st.path, lineno, tok[2:n + 8] + tok[n + 8:n + 9])
    _check_finite(st.path, lineno, vals)
    ranges, odom, t = vals[:n], vals[n + 3:n + 6], float(vals[n + 6])
    amin, inc = st.fov if st.fov is not None else default_fov(n)
    return LaserRecord(t, _make_scan(ranges, amin, inc, st.no_return_m, t), Pose2D.from_array(odom))


def _check_beams(st: _State, where: str, n: int) -> None:
    """The first good laser line sets the beam count; a later one must have it."""
    if st.n_beams is None:
        st.n_beams = n
    elif n != st.n_beams:
        raise EeslamInputError(st.path, where,
                               f"beam count {n} differs from the first scan's {st.n_beams}")


def _majority_beams(path: str, parsed: list[tuple[str, LaserRecord]]
                    ) -> tuple[list[LaserRecord], list[str]]:
    """``--skip-bad-lines``: keep the records with the beam count most records have (the
    earliest such count on a tie); the others' places (``"line N"``) are returned as bad."""
    counts = Counter(r.scan.ranges_m.size for _, r in parsed)
    if not counts:
        return [], []
    n = counts.most_common(1)[0][0]
    bad = [where for where, r in parsed if r.scan.ranges_m.size != n]
    for where in bad[:3]:
        log.warning("%s: %s: beam count differs from the log's %d, skipped", path, where, n)
    return [r for _, r in parsed if r.scan.ranges_m.size == n], bad


def _parse_robotlaser(st: _State, lineno: int, tok: list[str]) -> LaserRecord:
    if len(tok) < 9:
        raise EeslamInputError(st.path, f"line {lineno}", "ROBOTLASER1 line too short")
    head = _floats(st.path, lineno, tok[1:9])
    _check_finite(st.path, lineno, head)
    n = _count(st.path, lineno, tok[8], "ROBOTLASER1 beam count")
    if len(tok) < 9 + n + 1:
        raise EeslamInputError(st.path, f"line {lineno}", "ROBOTLASER1 line shorter than its "
                               f"{n} beams")
    m = _count(st.path, lineno, tok[9 + n], "ROBOTLASER1 remission count", low=0)
    if len(tok) != n + m + 24:
        raise EeslamInputError(st.path, f"line {lineno}",
                               f"ROBOTLASER1 with {n} beams/{m} remissions needs "
                               f"{n + m + 24} fields, got {len(tok)}")
    rest = _floats(st.path, lineno, tok[9:9 + n] + tok[10 + n + m:10 + n + m + 12])
    _check_finite(st.path, lineno, rest)
    ranges, tail = rest[:n], rest[n:]
    odom, t = tail[3:6], float(tail[11])
    start, res, max_range = float(head[1]), float(head[3]), float(head[4])
    amin, inc = st.fov if st.fov is not None else (start, res)
    return LaserRecord(t, _make_scan(ranges, amin, inc, st.no_return_m, t, max_range),
                       Pose2D.from_array(odom))


def _parse_odom(st: _State, lineno: int, tok: list[str]) -> np.ndarray:
    if len(tok) != 10:
        raise EeslamInputError(st.path, f"line {lineno}", f"ODOM needs 10 fields, got {len(tok)}")
    vals = _floats(st.path, lineno, tok[1:8])
    _check_finite(st.path, lineno, vals)
    return np.array([vals[6], vals[0], vals[1], vals[2]])


def read_carmen_log(
    path: str | Path,
    skip_bad_lines: bool = False,
    no_return_m: float = 80.0,
    fov: tuple[float, float] | None = None,
) -> LaserLog:
    """Read a CARMEN log (FLASER / ROBOTLASER1 / ODOM lines); see the module docstring."""
    p = str(path)
    st = _State(p, no_return_m, fov)
    parsed: list[tuple[str, LaserRecord]] = []
    odom: list[np.ndarray] = []
    skipped = 0
    parsers = {"FLASER": _parse_flaser, "ROBOTLASER1": _parse_robotlaser}
    for lineno, tok in token_lines(p):
        try:
            if tok[0] in parsers:
                rec = parsers[tok[0]](st, lineno, tok)
                if not skip_bad_lines:
                    _check_beams(st, f"line {lineno}", rec.scan.ranges_m.size)
                parsed.append((f"line {lineno}", rec))
            elif tok[0] == "ODOM":
                odom.append(_parse_odom(st, lineno, tok))
        except EeslamInputError:
            if not skip_bad_lines:
                raise
            skipped += 1
    records, bad = _majority_beams(p, parsed)
    if not records:
        raise EeslamInputError(p, "file", "no FLASER or ROBOTLASER1 lines that parse")
    return _finish(p, records, odom, skipped + len(bad))


def _finish(p: str, records: list[LaserRecord], odom: list[np.ndarray], skipped: int) -> LaserLog:
    records.sort(key=lambda r: r.t_s)
    o = np.array(odom, dtype=np.float64).reshape(-1, 4)
    if skipped:
        log.warning("%s: skipped %d bad lines", p, skipped)
    return LaserLog(p, tuple(records), o[:, 0].copy(), o[:, 1:].copy(), skipped)


def read_json_scans(
    path: str | Path,
    skip_bad_lines: bool = False,
    no_return_m: float = 80.0,
    fov: tuple[float, float] | None = None,
) -> LaserLog:
    """Read ``{"map": {"<ts>": {"range": [...], "x": .., "y": .., "theta": ..}}}`` scan dumps.

    Entries are sorted by timestamp; a bad entry is reported as ``"entry <ts>"``.
    """
    p = str(path)
    try:
        with open(p, encoding="utf-8") as fh:
            doc = json.load(fh)
    except OSError as exc:
        raise EeslamInputError(p, "file", f"cannot open ({exc.strerror})") from None
    except UnicodeDecodeError as exc:
        raise EeslamInputError(p, "file", f"not UTF-8 text (byte {exc.start})") from None
    except RecursionError:
        raise EeslamInputError(p, "file", "JSON nested too deeply") from None
    except json.JSONDecodeError as exc:
        raise EeslamInputError(p, f"line {exc.lineno}", f"invalid JSON ({exc.msg})") from None
    entries = doc.get("map") if isinstance(doc, dict) else None
    if not isinstance(entries, dict):
        raise EeslamInputError(p, "map", "expected a top-level object with a 'map' object")
    st = _State(p, no_return_m, fov)
    parsed: list[tuple[str, LaserRecord]] = []
    skipped = 0
    for key, ent in entries.items():
        try:
            rec = _parse_json_entry(st, key, ent)
            if not skip_bad_lines:
                _check_beams(st, f"entry {key}", rec.scan.ranges_m.size)
            parsed.append((f"entry {key}", rec))
        except EeslamInputError:
            if not skip_bad_lines:
                raise
            skipped += 1
    records, bad = _majority_beams(p, parsed)
    if not records:
        raise EeslamInputError(p, "map", "no scans that parse")
    return _finish(p, records, [], skipped + len(bad))


def _parse_json_entry(st: _State, key: str, ent: object) -> LaserRecord:
    where = f"entry {key}"
    try:
        t = float(key)
        assert isinstance(ent, dict)
        ranges = np.asarray(ent["range"], dtype=np.float64)
        pose = np.array([float(ent["x"]), float(ent["y"]), float(ent["theta"])])
    except (ValueError, TypeError, KeyError, AssertionError) as exc:
        raise EeslamInputError(st.path, where, f"bad scan entry ({exc!r})") from None
    if ranges.ndim != 1 or not 1 <= ranges.size <= MAX_BEAMS:
        raise EeslamInputError(st.path, where, "range must be a non-empty list of numbers")
    if not (math.isfinite(t) and np.all(np.isfinite(ranges)) and np.all(np.isfinite(pose))):
        raise EeslamInputError(st.path, where, "non-finite value")
    amin, inc = st.fov if st.fov is not None else default_fov(ranges.size)
    return LaserRecord(t, _make_scan(ranges, amin, inc, st.no_return_m, t), Pose2D.from_array(pose))


def read_laser_log(path: str | Path, skip_bad_lines: bool = False,
                   no_return_m: float = 80.0) -> LaserLog:
    """Read a CARMEN log or a JSON scan dump (chosen by the ``.json`` suffix)."""
    if str(path).lower().endswith(".json"):
        return read_json_scans(path, skip_bad_lines, no_return_m)
    return read_carmen_log(path, skip_bad_lines, no_return_m)
