"""Atomic file writes: a temporary file in the same folder, then :func:`os.replace`.

A reader (or a sweep killed at any moment) sees either the old file or the whole new one.
"""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any, BinaryIO

import numpy as np


def atomic_write_stream(path: Path, write: Callable[[BinaryIO], None]) -> None:
    """Call ``write(fh)`` on a temporary file in ``path``'s folder, then ``os.replace`` it over
    ``path``; the data streams to disk instead of being assembled in memory first."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        os.chmod(tmp, 0o644)  # mkstemp creates 0600; run folders are meant to be shared
        with os.fdopen(fd, "wb") as fh:
            write(fh)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def atomic_write_via(path: Path, write: Callable[[Path], None]) -> None:
    """Call ``write(tmp_path)`` for a writer that wants a file name (matplotlib, evo), with a
    unique temporary name in ``path``'s folder, then ``os.replace`` it over ``path``."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".part" + path.suffix,
                               dir=path.parent)
    os.close(fd)
    try:
        os.chmod(tmp, 0o644)  # mkstemp creates 0600; run folders are meant to be shared
        write(Path(tmp))
        os.replace(tmp, path)
    finally:
        Path(tmp).unlink(missing_ok=True)


def atomic_write_bytes(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file in the same folder and ``os.replace``."""
    def _write(fh: BinaryIO) -> None:
        fh.write(data)

    atomic_write_stream(path, _write)


def atomic_write_text(path: Path, text: str) -> None:
    """Atomic text write (UTF-8)."""
    atomic_write_bytes(path, text.encode("utf-8"))


def _json_default(obj: Any) -> Any:
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, Path):
        return str(obj)
    if hasattr(obj, "__dataclass_fields__"):
        return {k: getattr(obj, k) for k in obj.__dataclass_fields__}
    return str(obj)


def atomic_write_json(path: Path, obj: Any) -> None:
    """Atomic JSON write; numpy scalars/arrays are converted. Non-finite floats are written as
    ``Infinity``/``NaN`` (what Python's :mod:`json` reads back), e.g. the PSNR of identical maps."""
    atomic_write_text(path, json.dumps(obj, default=_json_default, indent=2, sort_keys=True) + "\n")
