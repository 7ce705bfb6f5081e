"""Where a physical execution departs from a grid solution's timing.

A grid solution assumes robots that stop and turn instantly: agent i is in cell c_i[k] at exactly
k·step_s. Real robots have velocity, acceleration and jerk limits, so the executed motion is later.
For every step k at which an agent ENTERS a new cell (waits and the start are skipped), its arrival is
the first executed instant, after its previous arrival, at which its centre is within `tolerance` of
that cell's centre; lag = arrival − k·step_s. Per agent: the largest lag (seconds and steps), the step
and cell where it happens, and cells never reached. For the team: the largest lag, and the largest
difference in lag between two agents entering cells at the same step — the departure that matters
for safety, since a grid solution is only collision-free if its agents keep to each other's timing.
"""

from __future__ import annotations

import numpy as np


def grid_departure(
    times: np.ndarray,
    positions: np.ndarray,
    cells: np.ndarray,
    frame,
    step_s: float,
    tolerance: float | None = None,
) -> dict:
    """times (K,), executed positions (N, K, 2), padded grid cells (N, T, 2) → the report section."""
    tol = 0.25 * frame.cell if tolerance is None else tolerance
    n, steps, _ = cells.shape
    centres = frame.centres(cells)  # (N, T, 2)
    lags = np.full((n, steps), np.nan)
    agents = []
    for i in range(n):
        entered = [k for k in range(1, steps) if (cells[i, k] != cells[i, k - 1]).any()]
        after, missed = 0, []
        for k in entered:
            hit = _first_within(positions[i], centres[i, k], after, tol)
            if hit is None:
                missed.append(k)
                continue
            after = hit
            lags[i, k] = times[after] - k * step_s
        row = {"agent": i, "moves": len(entered), "never_reached_steps": missed[:10]}
        if np.isfinite(lags[i]).any():
            k = int(np.nanargmax(lags[i]))
            row |= {
                "max_lag_s": float(lags[i, k]),
                "max_lag_steps": float(lags[i, k] / step_s),
                "at_step": k,
                "at_cell": cells[i, k].tolist(),
                "final_lag_s": float(lags[i, entered[-1]]) if entered[-1] not in missed else None,
            }
        agents.append(row)
    some = np.isfinite(lags).any(axis=0)  # steps at which at least one agent entered a cell
    spread = np.full(steps, np.nan)
    if some.any():
        spread[some] = np.nanmax(lags[:, some], axis=0) - np.nanmin(lags[:, some], axis=0)
    else:
        spread = None
    out = {
        "what": "lag = executed arrival at a cell centre (within tolerance_m) − grid time k·step_s, "
        "for every step at which an agent enters a new cell",
        "step_seconds": step_s,
        "tolerance_m": tol,
        "grid_makespan_s": (steps - 1) * step_s,
        "executed_seconds": float(times[-1]) if len(times) else 0.0,
        "agents": agents,
    }
    if spread is not None and np.isfinite(spread).any():
        i, k = np.unravel_index(np.nanargmax(lags), lags.shape)
        s = int(np.nanargmax(spread))
        out |= {
            "max_lag_s": float(lags[i, k]),
            "max_lag_agent": int(i),
            "max_lag_step": int(k),
            "max_lag_cell": cells[i, k].tolist(),
            "max_lag_difference_s": float(spread[s]),
            "max_lag_difference_step": s,
        }
    out["agents_never_reaching_a_cell"] = [a["agent"] for a in agents if a["never_reached_steps"]]
    return out


def _first_within(
    path: np.ndarray, point: np.ndarray, start: int, tol: float, chunk: int = 1024
) -> int | None:
    """First index ≥ start at which path (K, 2) is within tol of point; searched in chunks because the
    next arrival is usually near the last (memory stays O(chunk) on long executions)."""
    for j in range(start, len(path), chunk):
        hit = np.flatnonzero(np.linalg.norm(path[j : j + chunk] - point, axis=-1) <= tol)
        if len(hit):
            return j + int(hit[0])
    return None


def summary_line(section: dict, planner_info: dict) -> str:
    """One line for the terminal: grid makespan vs executed time, the worst lag and lag difference."""
    grid = planner_info.get("grid_solution", {})
    c = grid.get("conflicts", {})
    text = (
        f"grid: makespan {section['grid_makespan_s']:.1f} s ({section['step_seconds']:g} s/step), "
        f"executed {section['executed_seconds']:.1f} s"
    )
    if "max_lag_s" in section:
        text += (
            f"; max lag {section['max_lag_s']:.2f} s (agent {section['max_lag_agent']}, step "
            f"{section['max_lag_step']}, cell {tuple(section['max_lag_cell'])}), max lag difference "
            f"{section['max_lag_difference_s']:.2f} s"
        )
    if c:
        text += f"; grid conflicts: {c['vertex']} vertex, {c['swap']} swap"
    if grid.get("padded_agents"):
        text += f"; {len(grid['padded_agents'])} agents wait at their goals to the makespan"
    return text
