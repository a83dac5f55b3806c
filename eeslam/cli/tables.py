"""``eeslam-tables RESULTS_DIR``: measured Tables 3–4 and the claims, beside the paper's values.

Exit code 0 when every run folder counted, 1 when the tables were written but some run failed,
did not finish or was invalid (each is named, in the tables' status column and here), 2 on bad
input."""

from __future__ import annotations

import logging
import sys
from pathlib import Path

from eeslam.cli.argtypes import OneLineParser
from eeslam.errors import EeslamInputError
from eeslam.metrics.cost import REPORTED_COST_FORMULAS
from eeslam.report.make import make_tables


def main(argv: list[str] | None = None) -> int:
    p = OneLineParser(prog="eeslam-tables", description=__doc__)
    p.add_argument("results_dir", type=Path,
                   help="an experiment folder (<env>/<method>/<variant>/seed=<k>/ run folders)")
    p.add_argument("--out", type=Path, default=Path("paper_tables"), help="output folder")
    p.add_argument("--allow-missing", action="store_true",
                   help="skip malformed runs (named in the status column) instead of failing")
    p.add_argument("--reference", choices=("mc", "truth"), default="mc",
                   help="Table 3's reference map: the MC run of the same env and seed (the "
                        "paper's protocol) or the world's ground-truth map")
    p.add_argument("--convention", choices=("unit", "map_server"), default="unit",
                   help="map intensities for MSE/PSNR/SSIM: [0, 1] (default; the scale of the "
                        "paper's MSE column) or map_server's 0-254")
    p.add_argument("--registered", action="store_true",
                   help="score after the SE(2) registration search")
    p.add_argument("--pool", action="append", default=[], metavar="GLOB=LABEL",
                   help="one row group for every world whose name matches GLOB, e.g. "
                        "'gen_*=generated' (plans x seeds are its samples); repeatable")
    p.add_argument("--exploit", choices=("cumulative", "phase"), default="cumulative",
                   help="read the Ours Exploit row as the whole run or the phase alone")
    p.add_argument("--claims-cost-formula", choices=REPORTED_COST_FORMULAS, default="printed",
                   help="cost formula used by the cost claims")
    args = p.parse_args(argv)
    logging.basicConfig(level=logging.WARNING, format="%(levelname)s %(message)s")
    try:
        pools = []
        for item in args.pool:
            glob, sep, label = item.partition("=")
            if not sep or not glob or not label:
                raise EeslamInputError(None, "--pool", f"expected GLOB=LABEL, got {item!r}")
            pools.append((glob, label))
        paths, not_counted = make_tables(
            args.results_dir, args.out, allow_missing=args.allow_missing, exploit=args.exploit,
            claims_cost_formula=args.claims_cost_formula, reference=args.reference,
            convention=args.convention, registered=args.registered, pools=pools)
    except EeslamInputError as exc:
        print(f"eeslam-tables: error: {exc}", file=sys.stderr)
        return 2
    for path in paths:
        print(path)
    for _, _, folder, why in not_counted:
        print(f"eeslam-tables: not counted: {folder}: {why}", file=sys.stderr)
    return 1 if not_counted else 0


if __name__ == "__main__":
    raise SystemExit(main())
