"""Field parsers shared by every input schema (scenario, events, plan info, CLI options).

Each takes the raw value and `where` (the field's name for the message) and returns a checked Python
value or raises a one-line UserError that names the field and quotes the value only in bounded form
(`limits.short`). Bounds come from simplan.limits, never from here.
"""

from __future__ import annotations

import math

from simplan import limits
from simplan.errors import UserError
from simplan.geometry import Box, Circle, Obstacle
from simplan.limits import short

OBSTACLE_KEYS = {"circle": {"type", "center", "radius"}, "box": {"type", "center", "size", "yaw"}}


def number(value, where: str, lo: float | None = None, hi: float | None = None, positive: bool = False) -> float:
    """A finite real number (int or float, not bool), optionally within [lo, hi] and/or > 0."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        hint = ""
        if isinstance(value, str) and _looks_numeric(value):
            hint = " (a string: write numbers like 2.0, 0.5 or 1.0e-3, unquoted)"
        raise UserError(f"{where}: expected a number, got {short(value)}{hint}")
    if isinstance(value, int) and abs(value) > 1e300:  # float() of a 400-digit int overflows
        raise UserError(f"{where}: number out of range ({len(str(abs(value)))}-digit integer)")
    v = float(value)
    if not math.isfinite(v):
        raise UserError(f"{where}: must be finite, got {short(value)}")
    if positive and v <= 0:
        raise UserError(f"{where}: must be > 0, got {short(value)}")
    if (lo is not None and v < lo) or (hi is not None and v > hi):
        if lo is None or hi is None:  # one side only: '[{lo:g}, …' raised TypeError on None (time_limit=1e9)
            side = f"≥ {lo:g}" if hi is None else f"≤ {hi:g}"
            raise UserError(f"{where}: must be {side}{' and > 0' if positive else ''}, got {short(value)}")
        raise UserError(f"{where}: must be in [{lo:g}, {hi:g}], got {short(value)}")
    return v


def _looks_numeric(text: str) -> bool:
    try:
        float(text)
        return True
    except ValueError:
        return False


def integer(value, where: str, lo: int, hi: int) -> int:
    """A whole number (not bool, not float) in [lo, hi]."""
    if isinstance(value, bool) or not isinstance(value, int):
        raise UserError(f"{where}: expected a whole number, got {short(value)}")
    if not lo <= value <= hi:
        shown = short(value) if abs(value) < 10**20 else f"a {len(str(abs(value)))}-digit number"
        raise UserError(f"{where}: must be in {lo}..{hi}, got {shown}")
    return value


def coordinate(value, where: str) -> float:
    return number(value, where, -limits.COORD_MAX, limits.COORD_MAX)


def point(value, where: str, bound: float | None = None) -> tuple[float, float]:
    """[x, y], each |·| ≤ bound (default: the coordinate bound)."""
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise UserError(f"{where}: expected [x, y], got {short(value)}")
    b = limits.COORD_MAX if bound is None else bound
    return (number(value[0], f"{where}[0]", -b, b), number(value[1], f"{where}[1]", -b, b))


def mapping(value, where: str, allowed: set[str]) -> dict:
    """A mapping whose keys are all strings in `allowed`."""
    if not isinstance(value, dict):
        raise UserError(f"{where}: expected a mapping, got {type(value).__name__}")
    unknown = sorted(short(k) if not isinstance(k, str) else k for k in value if k not in allowed)
    if unknown:
        raise UserError(f"{where}: unknown key {short(unknown[0])} (allowed: {', '.join(sorted(allowed))})")
    return value


def optional_list(value, where: str, max_len: int) -> list:
    """A list, or nothing (key absent or null → []). `false`, 0 or '' are mistakes, not 'none'."""
    if value is None:
        return []
    if not isinstance(value, list):
        raise UserError(f"{where}: expected a list (or leave it out), got {type(value).__name__}")
    if len(value) > max_len:
        raise UserError(f"{where}: {len(value)} entries, at most {max_len}")
    return value


def text(value, where: str, max_len: int) -> str:
    """A non-empty printable string of at most max_len characters (no control characters)."""
    if not isinstance(value, str) or not value:
        raise UserError(f"{where}: expected a non-empty string, got {short(value)}")
    if len(value) > max_len:
        raise UserError(f"{where}: {len(value)} characters, at most {max_len}")
    if not value.isprintable():
        raise UserError(f"{where}: contains control characters ({short(value)})")
    return value


def obstacle(value, where: str) -> Obstacle:
    """A circle {type, center, radius} or a box {type, center, size, yaw?}, within the size bounds."""
    kind = value.get("type") if isinstance(value, dict) else value
    if not isinstance(kind, str) or kind not in OBSTACLE_KEYS:
        raise UserError(f"{where}.type: expected 'circle' or 'box', got {short(kind)}")
    mapping(value, where, OBSTACLE_KEYS[kind])
    for key in sorted(OBSTACLE_KEYS[kind] - {"yaw"}):
        if key not in value:
            raise UserError(f"{where}: missing '{key}'")
    center = point(value["center"], f"{where}.center")
    if kind == "circle":
        return Circle(center=center, radius=number(value["radius"], f"{where}.radius", limits.SIZE_MIN, limits.ARENA_MAX))
    size = point(value["size"], f"{where}.size", bound=limits.ARENA_MAX)
    if min(size) < limits.SIZE_MIN:
        raise UserError(f"{where}.size: side lengths must be ≥ {limits.SIZE_MIN} m, got {list(size)}")
    yaw = number(value.get("yaw", 0.0), f"{where}.yaw", -limits.ANGLE_MAX, limits.ANGLE_MAX)
    return Box(center=center, size=size, yaw=yaw)
