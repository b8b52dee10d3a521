"""Command-line argument types shared by every command: a bad number is refused while the
command line is parsed, in the option's own name, before anything is read or written.

Each type is a callable for argparse's ``type=``; it raises ArgumentTypeError with a
message that :mod:`cnnum.cli.main` prints as ``cnnum CMD: error: --opt: <message>``.
"""

from __future__ import annotations

import argparse
import math


def _number(text: str, kind):
    try:
        return kind(text)
    except ValueError:
        what = "an integer" if kind is int else "a number"
        raise argparse.ArgumentTypeError(f"must be {what}, got {text!r}") from None


def integer(minimum: int, name: str | None = None):
    """An integer >= ``minimum``; ``name`` is what the type is called in argparse messages."""
    def parse(text: str) -> int:
        value = _number(text, int)
        if value < minimum:
            bound = ">= 0" if minimum == 0 else f"of at least {minimum}"
            raise argparse.ArgumentTypeError(f"must be an integer {bound}, got {value}")
        return value
    parse.__name__ = name or f"integer >= {minimum}"
    return parse


def number(*, above: float | None = None, at_least: float | None = None,
           at_most: float | None = None):
    """A finite number, optionally > ``above``, >= ``at_least`` and at most ``at_most``."""
    bounds = [f"> {above:g}" if above is not None else "",
              f">= {at_least:g}" if at_least is not None else "",
              f"at most {at_most:g}" if at_most is not None else ""]
    wanted = " ".join(["a finite number", " and ".join(b for b in bounds if b)]).strip()

    def parse(text: str) -> float:
        value = _number(text, float)
        if not math.isfinite(value) or (above is not None and value <= above) \
                or (at_least is not None and value < at_least) \
                or (at_most is not None and value > at_most):
            raise argparse.ArgumentTypeError(f"must be {wanted}, got {text}")
        return value
    parse.__name__ = wanted
    return parse


seed = integer(0, "seed")                 # numpy seeds are integers >= 0
count = integer(1, "count")               # at least one of something
non_negative = integer(0, "count")        # zero means none
workers = integer(1, "workers")
positive = number(above=0)                # times, steps, rates, tolerances
non_negative_number = number(at_least=0)  # weights where 0 switches a term off


def scheduler(text: str) -> str:
    """A Dask scheduler address, checked for form here (reachability when it is used)."""
    from .parallel import scheduler_address_problem

    problem = scheduler_address_problem(text)
    if problem:
        raise argparse.ArgumentTypeError(problem)
    return text


def shape(text: str) -> tuple[int, int]:
    """A picture shape HxW, at least 3x3."""
    try:
        h, w = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected HxW, e.g. 24x24, got {text!r}") from None
    if h < 3 or w < 3:
        raise argparse.ArgumentTypeError(f"must be at least 3x3, got {text}")
    return h, w
