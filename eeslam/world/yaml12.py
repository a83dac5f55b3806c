"""YAML with the YAML 1.2 float syntax that ROS tools and OmegaConf write and read.

PyYAML follows YAML 1.1, where a float needs a dot: ``resolution: 5e-2`` (a valid map_server
file) loads as the *string* ``"5e-2"``. :func:`safe_load` is :func:`yaml.safe_load` plus the
YAML 1.2 core-schema float (``5e-2``, ``1E3``; OmegaConf's loader has the same resolver), so such
a value is the number it is and then goes through the usual range checks.
"""

from __future__ import annotations

import re
from typing import Any

import yaml

_FLOAT_12 = re.compile(
    r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
    |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
    |\.[0-9_]+(?:[eE][-+]?[0-9]+)?
    |[-+]?\.(?:inf|Inf|INF)
    |\.(?:nan|NaN|NAN))$""",
    re.X,
)


class SafeLoader12(yaml.SafeLoader):
    """``yaml.SafeLoader`` that also reads YAML 1.2 floats without a dot (``5e-2``)."""


SafeLoader12.add_implicit_resolver("tag:yaml.org,2002:float", _FLOAT_12,
                                   list("-+0123456789."))


def safe_load(text: str) -> Any:
    """Parse ``text`` like :func:`yaml.safe_load`, with YAML 1.2 floats (see module docstring)."""
    return yaml.load(text, Loader=SafeLoader12)  # noqa: S506 - a SafeLoader subclass
