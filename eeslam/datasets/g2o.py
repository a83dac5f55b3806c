"""A reader for 2-D g2o pose graphs (``VERTEX_SE2`` / ``EDGE_SE2`` lines), by ``gtsam.readG2o``.

``EDGE_SE2 i j dx dy dtheta I11 I12 I13 I22 I23 I33``: the measured pose of ``j`` in ``i``'s frame
and the upper triangle of its 3×3 information matrix in (x, y, theta) order. Graphs without
``VERTEX_SE2`` lines (Manhattan/M3500) are initialised by gtsam chaining the odometry edges
``i -> i + 1``.

gtsam does the reading (numbers, information matrices, the initial chain); a pass over the
lines before it keeps the project's messages, because gtsam accepts a line with too many or too
few fields silently and reports a non-numeric one without its line number.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from eeslam.errors import EeslamInputError


@dataclass(frozen=True)
class PoseGraphData:
    """Vertices ``ids`` (V,) with ``poses`` (V, 3); edges ``edges`` (E, 2) int, ``measurements``
    (E, 3) and ``information`` (E, 3, 3)."""

    ids: np.ndarray
    poses: np.ndarray
    edges: np.ndarray
    measurements: np.ndarray
    information: np.ndarray


_FIELDS = {"VERTEX_SE2": 5, "EDGE_SE2": 12}


def _check_lines(p: str) -> int:
    """The number of ``EDGE_SE2`` lines; a malformed SE2 line raises
    ``EeslamInputError(p, "line N", ...)``."""
    try:
        fh = open(p, encoding="utf-8")
    except OSError as exc:
        raise EeslamInputError(p, "file", f"cannot open ({exc.strerror})") from None
    n_edges = 0
    with fh:
        for lineno, line in enumerate(fh, start=1):
            tok = line.split()
            if not tok or tok[0] not in _FIELDS:
                continue
            if len(tok) != _FIELDS[tok[0]]:
                raise EeslamInputError(p, f"line {lineno}", f"wrong field count {len(tok)}")
            n_ids = 2 if tok[0] == "EDGE_SE2" else 1
            try:
                for i, t in enumerate(tok[1:]):
                    _ = int(t) if i < n_ids else float(t)  # vertex ids are integers
            except ValueError as exc:
                raise EeslamInputError(p, f"line {lineno}", f"non-numeric value ({exc})") from None
            n_edges += tok[0] == "EDGE_SE2"
    return n_edges


def _xytheta(pose: Any) -> tuple[float, float, float]:
    """``(x, y, theta)`` of a ``gtsam.Pose2`` (theta wrapped to ``[-pi, pi]`` by gtsam)."""
    return pose.x(), pose.y(), pose.theta()


def read_g2o(path: str | Path) -> PoseGraphData:
    """Read a 2-D g2o file; malformed lines raise ``EeslamInputError(path, "line N", ...)``."""
    import gtsam

    p = str(path)
    if _check_lines(p) == 0:
        raise EeslamInputError(p, "file", "no EDGE_SE2 lines")
    try:
        graph, values = gtsam.readG2o(p, False)
    except (RuntimeError, ValueError) as exc:
        raise EeslamInputError(p, "file", f"gtsam.readG2o: {exc}") from None
    factors: list[Any] = [graph.at(k) for k in range(graph.size())]  # BetweenFactorPose2
    edges = np.array([f.keys() for f in factors], dtype=np.int64).reshape(-1, 2)
    meas = np.array([_xytheta(f.measured()) for f in factors], dtype=np.float64).reshape(-1, 3)
    info = np.array([f.noiseModel().information() for f in factors], dtype=np.float64)
    ids = np.array(sorted(values.keys()), dtype=np.int64)
    poses = np.array([_xytheta(values.atPose2(int(k))) for k in ids], dtype=np.float64)
    return PoseGraphData(ids, poses.reshape(-1, 3), edges, meas, info.reshape(-1, 3, 3))
