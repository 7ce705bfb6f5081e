"""Find planners and planner-owned CLI commands by name through entry points.

The core never imports `planners/` by name; installed distributions declare
`[project.entry-points."simplan.planners"]` and `"simplan.commands"`. A planner class is checked against
the planner contract (simplan.protocol) when it is loaded.
"""

from __future__ import annotations

from importlib.metadata import entry_points

from simplan.errors import UserError
from simplan.limits import short
from simplan.protocol import check_planner


def planner_names() -> list[str]:
    return sorted({ep.name for ep in entry_points(group="simplan.planners")})


def planner_class(name: str):
    """The planner class registered as `name`, checked against the contract (not constructed: its class
    attributes, such as `grid_solutions`, can be read before any option is)."""
    eps = {ep.name: ep for ep in entry_points(group="simplan.planners")}
    if name not in eps:
        raise UserError(f"unknown planner {short(name)} (choices: {', '.join(sorted(eps)) or 'none installed'})")
    cls = eps[name].load()
    check_planner(name, cls)
    return cls


def make_planner(name: str, **options):
    """Construct the planner registered as `name` with keyword options (None values mean 'default')."""
    return planner_class(name)(**options)


def command_names() -> list[str]:
    """Names of the planner-owned subcommands, without importing them."""
    return sorted({ep.name for ep in entry_points(group="simplan.commands")})


def command_plugins(only: set[str] | None = None):
    """Callables `add(subparsers)` that register planner-owned subcommands (dataset, train, ...);
    `only`: load just these (importing a command can cost seconds: `train` imports torch)."""
    eps = sorted(entry_points(group="simplan.commands"), key=lambda e: e.name)
    return [ep.load() for ep in eps if only is None or ep.name in only]
