"""``eeslam-score RESULTS_DIR``: Table 3's map quality for every finished run, after the runs.

Scores each run's map against the MC run of the same environment and seed (the paper's
protocol) and against the world's ground-truth map, under every convention, and writes
``RESULTS_DIR/scores.json`` (:mod:`eeslam.report.scoring`). Entries whose runs did not change are
reused. ``eeslam-tables`` and ``eeslam-run -m`` (after a multirun) call the same function.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence
from pathlib import Path

from eeslam.cli.argtypes import OneLineParser
from eeslam.errors import EeslamInputError
from eeslam.report.scoring import score_results


def main(argv: Sequence[str] | None = None) -> int:
    """Console entry point; 0 on success, 2 on bad input."""
    p = OneLineParser(prog="eeslam-score", description=__doc__.split("\n")[0])
    p.add_argument("results_dir", type=Path, help="an experiment folder, e.g. results/paper")
    p.add_argument("--reference-method", default="MC",
                   help="the method whose map is the reference (default MC)")
    p.add_argument("--no-progress", action="store_true")
    args = p.parse_args(argv)
    from tqdm.auto import tqdm

    error = None
    with tqdm(desc="score", unit="run", disable=args.no_progress, file=sys.stderr) as bar:
        def tick(done: int, total: int) -> None:
            bar.total = total
            bar.update(done - bar.n)

        try:
            path = score_results(args.results_dir, args.reference_method, tick)
        except EeslamInputError as exc:
            error = exc
    if error is not None:  # after the bar has closed its line
        print(f"eeslam-score: error: {error}", file=sys.stderr)
        return 2
    print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
