"""Where the repository, the package's data (configs, shipped checkpoints) and the shared
real-data folder are.

Package data is named in configs as ``pkg://eeslam/<path inside the package>`` (Hydra's own
spelling for a package search path), so a wheel installed anywhere finds its shipped checkpoints;
:func:`resolve_path` is the one place such a name becomes a file path.

The shared data (``../shared/data`` next to the repository, see each folder's ``SOURCE.md``) can be
moved with the environment variable ``EESLAM_SHARED_DATA``.
"""

from __future__ import annotations

import os
from pathlib import Path

from eeslam.errors import EeslamInputError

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

#: The package folder (``eeslam/``): what ``pkg://eeslam/`` names.
PACKAGE_DIR = Path(__file__).resolve().parent

#: The shipped checkpoints (package data): ``<CHECKPOINTS_DIR>/<agent>/policy.pt``.
CHECKPOINTS_DIR = PACKAGE_DIR / "checkpoints"

#: The prefix of a path inside the installed package.
PKG_PREFIX = "pkg://eeslam/"


def resolve_path(path: str | Path, field: str = "path") -> Path:
    """The file a config names: ``pkg://eeslam/<rel>`` is ``<PACKAGE_DIR>/<rel>``; any other
    path is taken as given (a relative one from the working directory).

    >>> resolve_path("pkg://eeslam/checkpoints/ddpg_bee/policy.pt") == (
    ...     CHECKPOINTS_DIR / "ddpg_bee" / "policy.pt")
    True
    >>> resolve_path("/tmp/x.pt")
    PosixPath('/tmp/x.pt')
    """
    s = str(path)
    if s.startswith("pkg://"):
        if not s.startswith(PKG_PREFIX) or ".." in Path(s[len(PKG_PREFIX):]).parts:
            raise EeslamInputError(s, field, f"package paths must start with {PKG_PREFIX} and "
                                   "stay inside the package")
        return PACKAGE_DIR / s[len(PKG_PREFIX):]
    return Path(path)
