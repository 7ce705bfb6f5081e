"""argparse `type=` callables for bounded command-line options (no numpy: the CLI imports this before
the thread policy is applied). A bad value becomes argparse's one-line error, exit 2."""

from __future__ import annotations

import argparse
import math

from simplan.limits import short


def option_int(lo: int, hi: int):
    """argparse `type=`: a whole number in [lo, hi] (digits bounded before int() sees them)."""

    def parse(text: str) -> int:
        t = text.strip()
        if not (t.lstrip("+-").isdigit() and len(t) <= 20):
            raise argparse.ArgumentTypeError(f"expected a whole number in {lo}..{hi}, got {short(text)}")
        value = int(t)
        if not lo <= value <= hi:
            raise argparse.ArgumentTypeError(f"must be in {lo}..{hi}, got {short(text)}")
        return value

    return parse


def option_number(text: str) -> float:
    """argparse `type=`: any number float() reads, its range checked where it is used (argparse's own
    `type=float` quoted the whole argument in its error)."""
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {short(text)}") from None


def option_float(lo: float, hi: float, open_lo: bool = False):
    """argparse `type=`: a finite number in [lo, hi] (or (lo, hi] with open_lo)."""

    def parse(text: str) -> float:
        value = option_number(text)
        if not math.isfinite(value) or value > hi or value < lo or (open_lo and value == lo):
            left = "(" if open_lo else "["
            raise argparse.ArgumentTypeError(f"must be a number in {left}{lo:g}, {hi:g}], got {short(text)}")
        return value

    return parse


def option_text(text: str) -> str:
    """argparse `type=` for names and paths: non-empty (an empty value used to mean 'the default')."""
    if not text.strip():
        raise argparse.ArgumentTypeError("must not be empty (leave the option out for the default)")
    if len(text) > 4096 or not text.isprintable():
        raise argparse.ArgumentTypeError(f"not a usable name or path: {short(text)}")
    return text
