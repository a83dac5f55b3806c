"""TUM trajectory files (``timestamp tx ty tz qx qy qz qw``) for planar trajectories.

The harness keeps trajectories as float64 ``(T, 4)`` arrays ``[t_s, x_m, y_m, yaw_rad]`` in the
world frame. :func:`write_tum` writes them so that evo's ``read_tum_trajectory_file`` (and the
``evo_ape``/``evo_traj`` CLIs) read them: z = 0, the quaternion is a rotation about +z.

>>> import tempfile, pathlib
>>> traj = np.array([[0.0, 1.0, 2.0, 0.5], [0.2, 1.1, 2.0, -3.0]])
>>> p = pathlib.Path(tempfile.mkdtemp()) / "t.tum"
>>> write_tum(p, traj)
>>> bool(np.allclose(read_tum(p), traj))
True
"""

from __future__ import annotations

import logging
import math
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from eeslam.errors import EeslamInputError


def check_traj(traj: np.ndarray, name: str = "trajectory") -> np.ndarray:
    """Return ``traj`` as a float64 ``(T, 4)`` array (a copy), raising ``ValueError`` otherwise."""
    a = np.array(traj, dtype=np.float64, copy=True)
    if a.ndim != 2 or a.shape[1] != 4:
        raise ValueError(f"{name} must have shape (T, 4) [t_s, x_m, y_m, yaw_rad], got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} contains non-finite values")
    return a


def yaw_to_quat_xyzw(yaw_rad: np.ndarray) -> np.ndarray:
    """Quaternions ``(N, 4)`` ``[qx, qy, qz, qw]`` of rotations by ``yaw_rad`` about +z."""
    half = 0.5 * np.asarray(yaw_rad, dtype=np.float64)
    z = np.zeros_like(half)
    return np.stack([z, z, np.sin(half), np.cos(half)], axis=-1)


def quat_xyzw_to_yaw(q: np.ndarray) -> np.ndarray:
    """Yaw (rad, in ``(-pi, pi]``) of quaternions ``(N, 4)`` ``[qx, qy, qz, qw]``."""
    q = np.asarray(q, dtype=np.float64)
    qx, qy, qz, qw = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    return np.arctan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))


def _evo_trajectory(a: np.ndarray) -> Any:
    from evo.core.trajectory import PoseTrajectory3D

    q = yaw_to_quat_xyzw(a[:, 3])
    xyz = np.column_stack([a[:, 1], a[:, 2], np.zeros(len(a))])
    return PoseTrajectory3D(xyz, q[:, [3, 0, 1, 2]], a[:, 0])  # evo keeps quaternions wxyz


def write_tum(path: str | Path, traj: np.ndarray) -> None:
    """Write a ``(T, 4)`` ``[t_s, x_m, y_m, yaw_rad]`` trajectory as a TUM file (no header),
    with ``evo.tools.file_interface.write_tum_trajectory_file``."""
    from evo.tools import file_interface

    logging.getLogger("evo.tools.file_interface").setLevel(logging.WARNING)  # "saved to" per file
    file_interface.write_tum_trajectory_file(str(path), _evo_trajectory(check_traj(traj)))


def _bad_line(path: str | Path) -> EeslamInputError:
    """The project's message for the first malformed row (evo says only that one is): a wrong
    field count, a non-number, a non-finite number, bytes that are not UTF-8."""
    raw = Path(path).read_bytes()
    try:
        raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        lineno = raw[:exc.start].count(b"\n") + 1
        return EeslamInputError(path, f"line {lineno}", "not UTF-8 text")
    for i, line in enumerate(raw.decode("utf-8").splitlines(), start=1):
        s = line.strip()
        if not s or s.startswith("#"):
            continue
        parts = s.split()
        if len(parts) != 8:
            return EeslamInputError(path, f"line {i}", f"expected 8 numbers, got {len(parts)}")
        try:
            values = [float(p) for p in parts]
        except ValueError as exc:
            return EeslamInputError(path, f"line {i}", f"not a number: {exc}")
        if not all(math.isfinite(v) for v in values):
            return EeslamInputError(path, f"line {i}", "non-finite value (nan/inf)")
    return EeslamInputError(path, "line 1", "no poses in file")


def read_tum(path: str | Path) -> np.ndarray:
    """Read a TUM file (``evo.tools.file_interface.read_tum_trajectory_file``) into a ``(T, 4)``
    ``[t_s, x_m, y_m, yaw_rad]`` array.

    Lines starting with ``#`` and blank lines are skipped. Raises :class:`EeslamInputError`
    naming the file and line for a malformed row.
    """
    from evo.tools import file_interface

    if not Path(path).is_file():
        raise EeslamInputError(path, "file", "no such TUM file")
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # numpy's "empty input file" before evo's error
            traj = file_interface.read_tum_trajectory_file(str(path))
    except (file_interface.FileInterfaceException, ValueError, IndexError):  # incl. not UTF-8
        raise _bad_line(path) from None
    if traj.num_poses == 0:
        raise EeslamInputError(path, "line 1", "no poses in file")
    q = np.asarray(traj.orientations_quat_wxyz, dtype=np.float64)[:, [1, 2, 3, 0]]
    xyz = np.asarray(traj.positions_xyz, dtype=np.float64)
    if not (np.all(np.isfinite(q)) and np.all(np.isfinite(xyz))
            and np.all(np.isfinite(traj.timestamps))):
        raise _bad_line(path)
    return np.column_stack([np.asarray(traj.timestamps, dtype=np.float64), xyz[:, 0], xyz[:, 1],
                            quat_xyzw_to_yaw(q)])
