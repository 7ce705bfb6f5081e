"""simplan: diffusion-planned, physics-proven motions for teams of disc robots.

    import simplan
    run = simplan.run("swap-8", planner="diffusion", preset="fast", seed=0)
    run.save("runs/swap-8")

The public API (docs/api.md) is loaded on first use, so `import simplan` stays cheap and the CLI can
still choose thread and GL settings before numpy, torch or mujoco load.
"""

from __future__ import annotations

__version__ = "0.1.0"

# name → module that defines it
_PUBLIC = {
    "load_scenario": "simplan.api",
    "make_scenario": "simplan.api",
    "scenario_names": "simplan.api",
    "planner_names": "simplan.api",
    "make_plan": "simplan.api",
    "time_plan": "simplan.api",
    "run": "simplan.api",
    "execute": "simplan.api",
    "Run": "simplan.results",
    "Animation": "simplan.results",
    "UserError": "simplan.errors",
    "Scenario": "simplan.scenario",
    "Limits": "simplan.scenario",
    "Plan": "simplan.plan",
    "Reference": "simplan.timing",
    "Execution": "simplan.execution",
    "Circle": "simplan.geometry",
    "Box": "simplan.geometry",
}
__all__ = sorted(_PUBLIC)


def __getattr__(name: str):
    if name in _PUBLIC:
        import importlib

        value = getattr(importlib.import_module(_PUBLIC[name]), name)
        globals()[name] = value  # next access is a plain attribute
        return value
    raise AttributeError(f"module 'simplan' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_PUBLIC))
