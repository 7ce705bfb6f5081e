"""One entry point for every scenario spec: a builtin name, a YAML file, or a grid map `MAP.map@SCEN.scen:N`.

It sits above both the scenario layer and the map readers (simplan/formats/), so neither imports the other's
caller: the scenario module knows nothing of map files.
"""

from __future__ import annotations

from pathlib import Path

from simplan.errors import UserError
from simplan.formats.gridworld import is_map_spec, load_map_spec
from simplan.limits import check_path, short
from simplan.safe_yaml import load_yaml_file
from simplan.scenario import Scenario, builtin, scenario_from_dict


def load_scenario(spec: str | Path) -> Scenario:
    """A builtin name, a path to a YAML scenario file (read with simplan.safe_yaml), or a grid map
    `MAP.map@SCEN.scen:N[:cell=C]`."""
    spec = str(spec)
    if not spec.strip():
        raise UserError("scenario: empty name (a builtin name or a .yaml file)")
    if is_map_spec(spec):
        return load_map_spec(spec)
    path = check_path(spec, "scenario")
    if not (spec.endswith((".yaml", ".yml")) or path.exists()):
        return builtin(spec)
    if not path.is_file():
        raise UserError(f"scenario file not found: {short(spec)}")
    return scenario_from_dict(load_yaml_file(path), source=spec)
