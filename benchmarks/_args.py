"""Command-line pieces the benchmark scripts share: argument types that refuse what no run can use, and a runner
that prints the library's refusals as one line, as the ``topochannel`` command does."""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Callable

import topochannel as tc


def whole_number(low: int) -> Callable[[str], int]:
    """An ``argparse`` ``type`` reading a whole number >= ``low``."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
        if value < low:
            raise argparse.ArgumentTypeError(f"{text!r} must be at least {low}")
        return value

    return parse


positive_int = whole_number(1)  # plans per seed, cycles, samples...
non_negative_int = whole_number(0)  # a seed, rings of neighbours


def positive_seconds(text: str) -> float:
    """A finite time > 0 s (a loop's period), for ``argparse``'s ``type``."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number of seconds") from None
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"{text!r} must be a finite time > 0 s")
    return value


def run(main: Callable[[], None], name: str) -> None:
    """``main()``, with a refusal of the library's (a scene name, a planner field, a seed list) printed as one line
    and exit status 1, and Ctrl-C as status 130, without a traceback."""
    try:
        main()
    except tc.TopochannelError as exc:
        raise SystemExit(f"{name}: {exc}") from None
    except KeyboardInterrupt:
        print(f"{name}: interrupted", file=sys.stderr)
        raise SystemExit(130) from None
