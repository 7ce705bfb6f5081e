"""The Planner protocol: anything that turns a Scenario into a Plan.

Planners are found by name through the `simplan.planners` entry-point group (see pyproject.toml), so a
user's own package plugs in exactly like ours. A planner class is constructed with keyword options
(`cls(**options)`; it raises `UserError` for an option it does not take) and then called as
`planner.plan(scenario, seed=...)`. It must be deterministic for a given seed.
"""

from __future__ import annotations

import math
from typing import ClassVar, Protocol, runtime_checkable

from simplan.errors import UserError
from simplan.plan import Plan
from simplan.scenario import Scenario


@runtime_checkable
class Planner(Protocol):
    name: ClassVar[str]

    def plan(self, scenario: Scenario, seed: int = 0) -> Plan: ...


def reject_options(name: str, options: dict) -> None:
    """For planners that take no options: a clear error naming the first one given."""
    given = [k for k, v in options.items() if v is not None]
    if given:
        raise UserError(f"planner '{name}' takes no option '{given[0]}'")


def number_option(planner: str, option: str, value, default, lo: float, hi: float = math.inf, integer=False):
    """One planner option: None → default; else anything float() reads (bench and CLI pass strings),
    within [lo, hi], and a whole number when `integer`. Bad values are a one-line UserError."""
    if value is None:
        return default
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise UserError(f"planner '{planner}': option '{option}' must be a number, got {value!r}") from None
    if not (math.isfinite(v) and lo <= v <= hi):
        raise UserError(f"planner '{planner}': option '{option}' must be in [{lo}, {hi}], got {value!r}")
    if integer:
        if v != int(v):
            raise UserError(f"planner '{planner}': option '{option}' must be an integer, got {value!r}")
        return int(v)
    return v
