"""Pictures of worlds (matplotlib, Agg): the raster in grey, the analytic faces, the start pose.

``python -m eeslam.world.figures [OUT_DIR]`` writes ``env1.png``, ``env2.png``, ``env3.png`` and
the earlier layouts' ``envK_v1.png``, ``env1_v2.png`` (default ``docs/figures``).
"""

from __future__ import annotations

import logging
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402

from eeslam.world.base import World  # noqa: E402

log = logging.getLogger(__name__)


def plot_world(world: World, path: str | Path, dpi: int = 110) -> Path:
    """Draw ``world`` and save it as a PNG at ``path``; returns the path."""
    spec = world.spec
    extent = (
        spec.origin_x_m,
        spec.origin_x_m + spec.width_m,
        spec.origin_y_m,
        spec.origin_y_m + spec.height_m,
    )
    fig, ax = plt.subplots(figsize=(2.0 + 0.6 * spec.width_m, 1.4 + 0.6 * spec.height_m))
    try:
        ax.imshow(world.occupied, origin="lower", extent=extent, cmap="Greys", vmin=0, vmax=1.6,
                  interpolation="nearest")
        if world.segments_m is not None and len(world.segments_m):
            segs = np.asarray(world.segments_m).reshape(-1, 2, 2)
            ax.add_collection(LineCollection(list(segs), colors="black", linewidths=0.8))
        s = world.start
        ax.plot([s.x_m], [s.y_m], "o", color="tab:blue", markersize=7, label="start")
        ax.arrow(s.x_m, s.y_m, 0.45 * np.cos(s.yaw_rad), 0.45 * np.sin(s.yaw_rad),
                 width=0.04, color="tab:blue", length_includes_head=True)
        ax.set_title(f"{world.name}: {world.area_m2:g} m², {spec.resolution_m:g} m cells")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        ax.set_aspect("equal")
        ax.set_xlim(extent[0], extent[1])
        ax.set_ylim(extent[2], extent[3])
        ax.grid(True, linewidth=0.3, alpha=0.5)
        fig.tight_layout()
        out = Path(path)
        out.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(out, dpi=dpi)
    finally:
        plt.close(fig)
    log.info("wrote %s", out)
    return out


#: The built-in worlds pictured in ``docs/figures``: the paper's three and their earlier layouts.
FIGURE_WORLDS = ("env1", "env2", "env3", "env1_v1", "env2_v1", "env3_v1", "env1_v2")


def main(argv: list[str] | None = None) -> int:
    """Write the PNGs of the built-in worlds."""
    from eeslam.world.load import plan_world

    args = sys.argv[1:] if argv is None else argv
    out_dir = Path(args[0]) if args else Path("docs/figures")
    for name in FIGURE_WORLDS:
        plot_world(plan_world(name), out_dir / f"{name}.png")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
