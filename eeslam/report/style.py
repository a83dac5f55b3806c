"""The figures' one look: the matplotlib style file ``eeslam.mplstyle`` beside this module, the
method colours, the map key, and :func:`save_figure` (PNG and PDF, each written atomically).
"""

from __future__ import annotations

import logging
import os
from functools import partial
from pathlib import Path
from typing import Any

from eeslam.atomic import atomic_write_via

STYLE_PATH = Path(__file__).with_name("eeslam.mplstyle")
#: Formats every figure is written in (vector beside raster).
FORMATS = ("png", "pdf")
#: One colour per table row, the same in every figure.
METHOD_COLOURS = {"MC": "tab:gray", "FD": "tab:green", "DDS": "tab:red", "Ours": "tab:blue",
                  "OursGoal": "tab:cyan", "SB3": "tab:purple"}
#: map_server grey levels of the map key.
MAP_KEY = (("free", 254), ("occupied", 0), ("unknown", 205))


def use_style() -> None:
    """Apply the style (call after importing anything that changes rcParams, such as evo)."""
    import matplotlib.pyplot as plt

    os.environ.setdefault("MPLBACKEND", "Agg")
    plt.rcdefaults()
    plt.style.use(STYLE_PATH)


def method_colour(method: str) -> str | None:
    """The colour of ``method`` (``None``: the style's cycle)."""
    return METHOD_COLOURS.get(method)


def map_key_handles() -> list[Any]:
    """Legend patches naming the map's free / occupied / unknown grey levels."""
    from matplotlib.patches import Patch

    return [Patch(facecolor=str(v / 255), edgecolor="0.4", lw=0.5, label=name)
            for name, v in MAP_KEY]


def save_figure(fig: Any, png_path: Path) -> list[Path]:
    """Write ``fig`` as ``png_path`` and the same stem in every other of :data:`FORMATS`
    (each to a temporary name first, then moved); close it; return the paths."""
    import matplotlib.pyplot as plt

    logging.getLogger("fontTools").setLevel(logging.WARNING)  # PDF font subsetting chatter
    png_path = Path(png_path)
    png_path.parent.mkdir(parents=True, exist_ok=True)
    out = []
    for fmt in FORMATS:
        path = png_path.with_suffix(f".{fmt}")
        atomic_write_via(path, partial(fig.savefig, format=fmt))
        out.append(path)
    plt.close(fig)
    return out
