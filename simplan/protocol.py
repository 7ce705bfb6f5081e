"""The planner contract: what the core may call on a planner, checked when a planner is registered.

A planner class is constructed with keyword options (`cls(**options)`; it raises `UserError` for an
option it does not take) and called as `planner.plan(scenario, seed=..., prior=None)`, deterministic for
a given seed. `prior` is the closed loop's warm start (an object with `trajectory` (N, T, 2) and `mask`
(N, T)); a planner that has no use for it accepts and ignores it. How the closed loop should treat a
planner's plans is the planner's business: it may set a `loop_hints` class attribute (LoopHints).
A planner whose plans are grid solutions (every waypoint a cell centre of `scenario.grid`, one cell per
step: it plans only grid map scenarios) says so with a class attribute `grid_solutions = True`; the
core then knows before planning that its plan can be written as a `.txt` solution, and that it cannot
replan in the closed loop (the robots' simulated states lie off the cell centres).
"""

from __future__ import annotations

import inspect
from dataclasses import dataclass
from typing import ClassVar, Protocol, runtime_checkable

from simplan.errors import UserError
from simplan.plan import Plan
from simplan.scenario import Scenario


@runtime_checkable
class Planner(Protocol):
    name: ClassVar[str]

    def plan(self, scenario: Scenario, seed: int = 0, prior=None) -> Plan: ...


@dataclass(frozen=True)
class LoopHints:
    """What the closed loop needs to know about a planner's plans. The defaults fit a planner that plans
    at the robots' limits and ignores priors."""

    uses_prior: bool = False  # the loop hands each replan the shifted remainder of the last plan
    timing_speedup: float = 1.0  # plans are timed on dt / speedup (ruckig never speeds a plan up)
    captured_radius: float | None = None  # disc the others see for a robot running straight in; None: r


def loop_hints(planner) -> LoopHints:
    hints = getattr(planner, "loop_hints", None)
    return hints if isinstance(hints, LoopHints) else LoopHints()


def plans_grid_solutions(planner) -> bool:
    """Whether a planner (class or object) declares `grid_solutions = True` (see the module doc)."""
    return getattr(planner, "grid_solutions", False) is True


def check_planner(name: str, cls) -> None:
    """A one-line UserError unless `cls` follows the contract: a `plan(scenario, seed, prior=None)`."""
    contract = "plan(scenario, seed=0, prior=None)"
    plan = getattr(cls, "plan", None)
    if not callable(plan):
        raise UserError(f"planner '{name}' ({cls!r}) has no method {contract}")
    try:
        params = inspect.signature(plan).parameters
    except (TypeError, ValueError):
        raise UserError(f"planner '{name}': cannot read the signature of its plan()") from None
    if any(p.kind is p.VAR_KEYWORD for p in params.values()):
        return
    missing = [k for k in ("scenario", "seed", "prior") if k not in params]
    prior = params.get("prior")
    if missing or prior.default is not None:
        raise UserError(
            f"planner '{name}': plan() must be {contract} (missing or wrong: {missing or ['prior']})"
        )
