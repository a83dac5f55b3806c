"""Where the repository and the shared real-data folder are.

The shared data (``../shared/data`` next to the repository, see each folder's ``SOURCE.md``) can be
moved with the environment variable ``EESLAM_SHARED_DATA``.
"""

from __future__ import annotations

import os
from pathlib import Path

#: The repository root (the folder holding ``pyproject.toml``).
REPO_ROOT = Path(__file__).resolve().parents[1]


def shared_data_dir() -> Path:
    """The shared data folder: ``$EESLAM_SHARED_DATA`` if set, else ``<repo>/../shared/data``."""
    env = os.environ.get("EESLAM_SHARED_DATA")
    if env:
        return Path(env).expanduser().resolve()
    return (REPO_ROOT / ".." / "shared" / "data").resolve()


def shared_data_path(*parts: str) -> Path:
    """A path inside :func:`shared_data_dir` (not checked for existence)."""
    return shared_data_dir().joinpath(*parts)


#: The Hydra config tree (``conf/``): every group's named settings (``conf/<group>/<name>.yaml``).
CONF_DIR = Path(__file__).resolve().parent / "conf"
