"""``make_tables``: results folder → ``table3.*``, ``table4.*`` and ``claims.md``."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from eeslam.metrics.cost import COST_FAMILY, REPORTED_COST_FORMULAS
from eeslam.report.claims import claims_markdown, evaluate_claims
from eeslam.report.published import PUBLISHED_DIR
from eeslam.report.results import DEFAULT_CONVENTION, ResultsSet, load_results, row_values
from eeslam.report.scoring import score_results
from eeslam.report.tables import (
    TABLE3_COLS,
    TABLE4_COLS,
    build_table3,
    build_table4,
    write_atomic,
    write_table,
)

TABLE3_TITLE = ("Table 3 (measured): the quality comparison of SLAM map in three environments")
TABLE4_TITLE = "Table 4 (measured): path length, time, grid completeness and cost"


REFERENCE_TEXT = {
    "mc": "the MC run of the same environment and seed (the paper's protocol; MC is its own "
          "reference)",
    "truth": "the world's ground-truth map",
}
CONVENTION_TEXT = {
    "unit": "[0, 1] intensities (free 1, occupied 0, unknown 0.5, peak 1)",
    "map_server": "map_server intensities (free 254, occupied 0, unknown 205, peak 255)",
}


def _notes3(rs: ResultsSet) -> str:
    reg = "registered" if rs.registered else "unregistered"
    return ("Each cell: mean ± 95 % t-interval half-width over seeds; `paper` is the published "
            "value (paper_tables/published/table3.csv); Δ = measured − paper. Each map is scored "
            f"against {REFERENCE_TEXT[rs.reference]}, {CONVENTION_TEXT[rs.convention]}, {reg} "
            "(`eeslam-score`, scores.json; `eeslam-tables --reference/--convention/--registered` "
            "for the others).")


def _notes4(exploit: str) -> str:
    formulas = "; ".join(f"`{f}`: {COST_FAMILY[f].description}" for f in REPORTED_COST_FORMULAS)
    return ("Each cell: mean ± 95 % t-interval half-width over seeds; `paper` is the published "
            f"value; Δ = measured − paper. Cost formulas: {formulas}. The paper's cost column is "
            "reproduced only by `unhalved` with values truncated to one decimal (eeslam-audit). "
            f"Ours Exploit rows are read as `{exploit}` "
            "(cumulative = from the start of the run to the end of exploitation).")


def make_tables(
    results_dir: str | Path,
    out_dir: str | Path = "paper_tables",
    allow_missing: bool = False,
    exploit: str = "cumulative",
    claims_cost_formula: str = "printed",
    published_dir: Path = PUBLISHED_DIR,
    reference: str = "mc",
    convention: str = DEFAULT_CONVENTION,
    registered: bool = False,
    pools: Sequence[tuple[str, str]] = (),
) -> tuple[list[Path], list[tuple[str, str, str, str]]]:
    """Score the runs (:func:`eeslam.report.scoring.score_results`), then write the measured
    Tables 3–4 (md, csv, tex) and claims.md; returns the paths written and the run folders that
    did not count (``(scenario, method, folder, reason)``: failed, unfinished or invalid)."""
    if exploit not in ("cumulative", "phase"):
        raise ValueError(f"exploit must be 'cumulative' or 'phase', got {exploit!r}")
    if reference not in REFERENCE_TEXT or convention not in CONVENTION_TEXT:
        raise ValueError(f"unknown reference {reference!r} or convention {convention!r}")
    if Path(results_dir).is_dir():
        score_results(results_dir)
    rs = load_results(results_dir, allow_missing=allow_missing, reference=reference,
                      convention=convention, registered=registered, pools=pools)
    out = Path(out_dir)
    h3 = {q: label for q, label, _ in TABLE3_COLS}
    h4 = {q: label for q, label, _ in TABLE4_COLS}
    h4.update({f"cost[{f}]": f"Cost (J/m²) [{f}]" for f in REPORTED_COST_FORMULAS})
    paths = write_table(out, "table3", build_table3(rs, published_dir), TABLE3_TITLE, h3,
                        _notes3(rs))
    paths += write_table(out, "table4", build_table4(rs, REPORTED_COST_FORMULAS, exploit,
                                                     published_dir), TABLE4_TITLE, h4,
                         _notes4(exploit))
    paths.append(write_claims(rs, out / "claims.md", claims_cost_formula, exploit))
    return paths, list(rs.skipped)


def write_claims(rs: ResultsSet, path: Path, cost_formula: str, exploit: str) -> Path:
    def get(scenario: str, row: str, quantity: str) -> np.ndarray | None:
        return row_values(rs, scenario, row, quantity, cost_formula=cost_formula,
                          exploit=exploit)

    text = claims_markdown(evaluate_claims(get), cost_formula)
    if rs.skipped:
        text += "\nNot counted (failed, unfinished or invalid):\n\n" + "".join(
            f"- {folder}: {why}\n" for _, _, folder, why in rs.skipped)
    write_atomic(path, text)
    return path
