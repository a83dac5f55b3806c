"""``eeslam-bench [AREA ...]``: run each area's benchmark (``eeslam.bench.<area>.run()``).

Areas run in the order sim, slam, planning, metrics, train, sweep, then any other module found
in :mod:`eeslam.bench`. Each writes ``results/bench/<area>.json`` itself; this command prints a
summary (wall time and ``ratio_vs_reference`` per area). An area whose module does not exist is
reported as missing, one that raises as failed; neither stops the others. Exit code: 0 when
every requested area ran, 1 otherwise, 2 for an unknown area name given on the command line.
"""

from __future__ import annotations

import importlib
import importlib.util
import logging
import pkgutil
import sys
import time
from collections.abc import Sequence
from typing import Any

from eeslam.cli.argtypes import OneLineParser

AREAS: tuple[str, ...] = ("sim", "slam", "planning", "metrics", "train", "sweep")


def discover_areas() -> list[str]:
    """The known areas first, then any other ``eeslam.bench`` module with a ``run``."""
    import eeslam.bench as pkg

    found = [m.name for m in pkgutil.iter_modules(pkg.__path__) if not m.name.startswith("_")]
    return list(AREAS) + sorted(set(found) - set(AREAS))


def run_area(area: str) -> dict[str, Any]:
    """Import and run one area; ``{"area", "status", "wall_s", "result"|"error"}``."""
    name = f"eeslam.bench.{area}"
    if importlib.util.find_spec(name) is None:
        return {"area": area, "status": "missing", "wall_s": 0.0,
                "error": f"no module {name} (not built yet)"}
    t0 = time.perf_counter()
    try:
        module = importlib.import_module(name)
        result = module.run()
    except Exception as exc:  # a broken area must not hide the others
        logging.getLogger(__name__).exception("bench %s failed", area)
        return {"area": area, "status": "failed", "wall_s": time.perf_counter() - t0,
                "error": f"{type(exc).__name__}: {exc}"}
    return {"area": area, "status": "ok", "wall_s": time.perf_counter() - t0, "result": result}


def _ratio(result: object) -> str:
    if isinstance(result, dict) and result.get("ratio_vs_reference") is not None:
        value = result["ratio_vs_reference"]
        return f"{value:.3g}" if isinstance(value, int | float) else str(value)
    return "-"


def main(argv: Sequence[str] | None = None) -> int:
    """Console entry point."""
    parser = OneLineParser(prog="eeslam-bench", description=__doc__.split("\n")[0])
    parser.add_argument("areas", nargs="*", help=f"subset of {', '.join(AREAS)} (default: all)")
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.WARNING, format="%(levelname)s %(name)s: %(message)s")
    known = discover_areas()
    unknown = [a for a in args.areas if a not in known]
    if unknown:
        print(f"eeslam-bench: error: unknown area(s) {unknown}; known: {known}", file=sys.stderr)
        return 2
    rows = []
    for area in args.areas or known:
        print(f"eeslam-bench: {area} ...", flush=True)
        rows.append(run_area(area))
    print(f"\n{'area':<10} {'status':<8} {'wall s':>8}  ratio_vs_reference / note")
    for r in rows:
        note = _ratio(r.get("result")) if r["status"] == "ok" else r.get("error", "")
        print(f"{r['area']:<10} {r['status']:<8} {r['wall_s']:>8.1f}  {note}")
    print("results: results/bench/<area>.json")
    return 0 if all(r["status"] == "ok" for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
