"""argparse pieces shared by the CLIs: one-line errors and range-checked numbers."""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable
from typing import Any


class OneLineParser(argparse.ArgumentParser):
    """argparse whose errors are one line on stderr (no usage block), exit code 2."""

    def error(self, message: str) -> Any:
        self.exit(2, f"{self.prog}: error: {message}\n")


def number(low: float, high: float, integer: bool = False) -> Callable[[str], float]:
    """An argparse type: a finite number (an integer if ``integer``) in ``[low, high]``."""
    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            value = math.nan
        if not (math.isfinite(value) and low <= value <= high) or (integer and
                                                                   value != int(value)):
            kind = "an integer" if integer else "a number"
            raise argparse.ArgumentTypeError(f"got {text!r:.40}; allowed: {kind} in "
                                             f"[{low:g}, {high:g}]")
        return int(value) if integer else value
    return parse
