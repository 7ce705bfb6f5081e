"""Helpers for planners' options. The planner contract itself (plan(scenario, seed, prior=None), loop
hints) is simplan.protocol, checked when the registry loads a planner: planners are found by name through
the `simplan.planners` entry-point group (see pyproject.toml), so a user's own package plugs in exactly
like ours.
"""

from __future__ import annotations

import math

from simplan.errors import UserError
from simplan.limits import short


def reject_options(name: str, options: dict, accepted: tuple[str, ...] = ()) -> None:
    """Options a planner's constructor caught in **options (None values mean 'default'): a clear error
    naming the first one given, and the options it does take."""
    given = [k for k, v in options.items() if v is not None]
    if given:
        known = f" (options: {', '.join(accepted)})" if accepted else ""
        raise UserError(f"planner '{name}' takes no option {short(given[0])}{known}")


def number_option(planner: str, option: str, value, default, lo: float, hi: float = math.inf, integer=False):
    """One planner option: None → default; else anything float() reads (bench and CLI pass strings),
    within [lo, hi], and a whole number when `integer`. Bad values are a one-line UserError."""
    if value is None:
        return default
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise UserError(f"planner '{planner}': option '{option}' must be a number, got {short(value)}") from None
    if not (math.isfinite(v) and lo <= v <= hi):
        raise UserError(f"planner '{planner}': option '{option}' must be in [{lo}, {hi}], got {short(value)}")
    if integer:
        if v != int(v):
            raise UserError(f"planner '{planner}': option '{option}' must be an integer, got {short(value)}")
        return int(v)
    return v


def bool_option(name: str, option: str, value, default: bool) -> bool:
    """A yes/no planner option: None → default; a bool, or true/false, 1/0, yes/no, on/off (bench and CLI
    pass strings: `bool("no")` is True, so never plain bool())."""
    if value is None:
        return default
    text = str(value).strip().lower()
    if isinstance(value, bool) or text in ("true", "false", "1", "0", "yes", "no", "on", "off"):
        return text in ("true", "1", "yes", "on")
    raise UserError(f"planner '{name}': option '{option}' must be true or false, got {short(value)}")
