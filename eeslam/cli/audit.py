"""``eeslam-audit``: recompute the paper's derived numbers and report what reproduces."""

from __future__ import annotations

import json
import logging
import sys
from pathlib import Path

from eeslam.audit import format_report, run_audit
from eeslam.cli.argtypes import OneLineParser
from eeslam.errors import EeslamInputError
from eeslam.report.published import PUBLISHED_DIR


def main(argv: list[str] | None = None) -> int:
    parser = OneLineParser(prog="eeslam-audit", description=__doc__)
    parser.add_argument("--json", action="store_true", help="print the findings as a JSON list")
    parser.add_argument("--published", type=Path, default=PUBLISHED_DIR,
                        help="folder with table2.csv, table3.csv, table4.csv, environments.csv")
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.WARNING)
    try:
        checks = run_audit(args.published)
    except EeslamInputError as exc:
        print(f"eeslam-audit: error: {exc}", file=sys.stderr)
        return 2
    if args.json:
        sys.stdout.write(json.dumps([c.to_json() for c in checks], indent=2) + "\n")
    else:
        sys.stdout.write(format_report(checks))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
