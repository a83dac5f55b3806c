"""Try every bad input of issue #20 (tests/unit/hardening_cases.py) and print the table of
docs/HARDENING.md and the count tried / handled.

    .venv/bin/python tests/hardening_count.py [--markdown]

Exit code 0 when every case is handled, 1 otherwise.
"""

from __future__ import annotations

import sys
import tempfile
from collections import Counter
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent / "unit"))

from hardening_cases import CASES, LEGIT, try_case  # noqa: E402


def main(argv: list[str]) -> int:
    markdown = "--markdown" in argv
    handled, per_kind, total = 0, Counter(), Counter()
    rows = []
    with tempfile.TemporaryDirectory() as base:
        for i, case in enumerate(CASES):
            tmp = Path(base) / f"case{i}"
            tmp.mkdir()
            out = try_case(case, tmp)
            handled += out.handled
            total[case.kind] += 1
            per_kind[case.kind] += out.handled
            expected = "runs" if case.needle is None else "exit 2, one line"
            got = (out.text.splitlines() or ["ok"])[-1][:150].replace("|", "\\|")
            got = got.replace(base, "$TMP")
            rows.append(f"| {i + 1} | {case.kind} | `{case.how}` | {case.what} | {expected} | "
                        f"{'yes' if out.handled else '**NO**'} (rc {out.rc}): {got} |")
            if not markdown:
                print(f"{'ok ' if out.handled else 'BAD'} {case.id}: rc={out.rc} {got}")
    if markdown:
        print("| # | class | entry | input | expected | handled (exit code): message |")
        print("|---|---|---|---|---|---|")
        print("\n".join(rows))
        print()
    bad = sum(n for k, n in total.items() if k != LEGIT)
    print(f"tried {len(CASES)} inputs ({bad} bad, {total[LEGIT]} legitimate): "
          f"{handled} handled, {len(CASES) - handled} not")
    for kind in sorted(total):
        print(f"  {kind}: {per_kind[kind]}/{total[kind]}")
    return 0 if handled == len(CASES) else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
