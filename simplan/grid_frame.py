"""Where a grid map's cells lie in metres (x = column, east; y = row from the top, world y north).

A value of the scenario layer: `Scenario.grid` holds one when the scenario came from a grid map, and a
saved scenario YAML carries it back. The map readers themselves live in simplan/formats/.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from simplan.errors import UserError
from simplan.limits import GRID_SIDE_MAX as MAX_SIDE
from simplan.limits import PLAN_STEP_MAX, RADIUS_MIN, short

_FRAME_KEYS = {"map", "scen", "agents", "width_cells", "height_cells", "cell_m", "axes"}


@dataclass(frozen=True)
class GridFrame:
    """Where a scenario's grid lies in metres; recorded in report.json's scenario_spec under `grid`."""

    map_name: str
    width: int  # columns
    height: int  # rows
    cell: float  # metres per cell side
    scen_name: str | None = None
    agents: int | None = None

    def centres(self, cells) -> np.ndarray:
        """(..., 2) integer cells (x = column, y = row) → (..., 2) world metres of their centres."""
        c = np.asarray(cells, float)
        return np.stack([(c[..., 0] + 0.5) * self.cell, (self.height - c[..., 1] - 0.5) * self.cell], axis=-1)

    def cells(self, points: np.ndarray, tolerance: float = 1e-6) -> np.ndarray | None:
        """(..., 2) world points → integer cells, or None unless every point is a cell centre."""
        p = np.asarray(points, float)
        x = p[..., 0] / self.cell - 0.5
        y = self.height - 0.5 - p[..., 1] / self.cell
        xi, yi = np.rint(x), np.rint(y)
        if np.abs(x - xi).max() * self.cell > tolerance or np.abs(y - yi).max() * self.cell > tolerance:
            return None
        return np.stack([xi, yi], axis=-1).astype(int)

    @staticmethod
    def from_dict(data, where: str) -> GridFrame:
        """Back from `to_dict` (a saved scenario YAML); `axes` is documentation and not read."""
        if not isinstance(data, dict):
            raise UserError(f"{where}: expected a mapping")
        unknown = sorted(set(map(str, data)) - _FRAME_KEYS)
        if unknown:
            raise UserError(
                f"{where}: unknown key '{unknown[0]}' (allowed: {', '.join(sorted(_FRAME_KEYS))})"
            )
        for key in ("map", "width_cells", "height_cells", "cell_m"):
            if key not in data:
                raise UserError(f"{where}: missing '{key}'")
        w, h, cell = data["width_cells"], data["height_cells"], data["cell_m"]
        for key, v in (("width_cells", w), ("height_cells", h)):
            if isinstance(v, bool) or not isinstance(v, int) or not 1 <= v <= MAX_SIDE:
                raise UserError(f"{where}.{key}: expected an integer in 1..{MAX_SIDE}, got {v!r}")
        if (  # --cell's bounds: one grid step is one plan step (1e-300 gave cell -9223372036854775808)
            isinstance(cell, bool)
            or not isinstance(cell, (int, float))
            or not (math.isfinite(cell) and 2 * RADIUS_MIN <= cell <= PLAN_STEP_MAX)
        ):
            raise UserError(f"{where}.cell_m: expected a number in [{2 * RADIUS_MIN:g}, {PLAN_STEP_MAX:g}], got {short(cell)}")
        agents = data.get("agents")
        if agents is not None and (isinstance(agents, bool) or not isinstance(agents, int) or agents < 1):
            raise UserError(f"{where}.agents: expected an integer ≥ 1, got {agents!r}")
        names = [data["map"], data.get("scen")]
        if not isinstance(names[0], str) or not (names[1] is None or isinstance(names[1], str)):
            raise UserError(f"{where}: map and scen must be file names (strings)")
        return GridFrame(names[0], w, h, float(cell), names[1], agents)

    def to_dict(self) -> dict:
        return {
            "map": self.map_name,
            "scen": self.scen_name,
            "agents": self.agents,
            "width_cells": self.width,
            "height_cells": self.height,
            "cell_m": self.cell,
            "axes": "x = column (east), y = row counted from the top; world y points north: "
            "cell (x, y) centre = ((x + 0.5)·cell, (height − y − 0.5)·cell)",
        }
