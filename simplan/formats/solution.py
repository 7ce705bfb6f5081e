"""Grid solutions in (MAPF solvers' outputs) and out: one cell per agent per time step.

Accepted files (cells are (x, y) = (column, row) of the .map, as in .scen files):
- text, one agent a line, as CBS/EECBS/LNS write it: `Agent 0:(3,4)->(3,5)->(4,5)->` ("->" between
  cells, a trailing one is fine, an optional `(cost…)` after the agent number);
- LaCAM's log: a `solution=` line, then one line per time step `t:(x,y),(x,y),…` (one cell per agent);
- CSV, one agent a line: `agent,x0,y0,t0,x1,y1,t1,…` (an optional header line starting `agent`);
- YAML: libMultiRobotPlanning's `schedule: {agent0: [{x: 3, y: 4, t: 0}, …], …}`, or a list with
  one path per item, each a list of `[x, y, t]`.
Where times are given they start at 0 and increase; a gap means the agent waits in its cell until the
step before the next listed time. Paths shorter than the longest wait at their last cell (the goal),
and the plan says which agents were padded so.

Checked before anything runs (one-line errors with line and column where the file has them): one path
per task, each starting on its task's start and ending on its goal, on free cells of the map, moving
to one of the 4 neighbours or waiting at every step. Vertex and swap conflicts between agents are NOT
errors: they are counted in the plan's info, and physics shows what they cost.
"""

from __future__ import annotations

import csv
import io
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from simplan.errors import UserError
from simplan.formats.movingai import GridMap, Task, read_text_lines
from simplan.limits import PLAN_DT_RANGE
from simplan.limits import PLAN_POINTS_MAX as MAX_POINTS
from simplan.limits import WAYPOINTS_MAX as MAX_STEPS
from simplan.plan import Plan


@dataclass
class ParsedPath:
    cells: list[tuple[int, int]] = field(default_factory=list)
    times: list[int] = field(default_factory=list)
    where: list[str] = field(default_factory=list)  # "line L, column C" (or "point k") of each cell


@dataclass(frozen=True, eq=False)
class GridSolution:
    paths: tuple[np.ndarray, ...]  # per agent (T_i, 2) int cells (x, y); index = time step
    source: str
    padded: tuple[int, ...] = ()  # agents whose path was shorter than the makespan

    @property
    def makespan(self) -> int:
        return max(len(p) for p in self.paths) - 1

    def padded_cells(self) -> np.ndarray:
        """(N, makespan + 1, 2): every path held at its last cell to the common length."""
        steps = self.makespan + 1
        return np.stack([np.concatenate([p, np.repeat(p[-1:], steps - len(p), axis=0)]) for p in self.paths])


# ---------------------------------------------------------------- reading


_CELL = re.compile(r"\(\s*(-?\d{1,7})\s*,\s*(-?\d{1,7})\s*\)")
_AGENT = re.compile(r"\s*Agent\s+(\d{1,7})\s*(\([^)]*\))?\s*:")


def _cells_of(text: str, line_no: int, offset: int, sep: str, path: Path) -> list[tuple[int, int, str]]:
    """(x, y, where) of each `(x,y)` in text, which must be cells separated by `sep` and nothing else."""
    out, pos = [], 0
    while pos < len(text):
        rest = text[pos:]
        stripped = rest.lstrip()
        if not stripped:
            break
        pos += len(rest) - len(stripped)
        if out:
            if not text.startswith(sep, pos):
                raise UserError(f"{path}:{line_no}:{offset + pos + 1}: expected {sep!r} or end of line")
            pos += len(sep)
            pos += len(text[pos:]) - len(text[pos:].lstrip())
            if pos >= len(text):
                break  # a trailing separator
        m = _CELL.match(text, pos)
        if not m:
            raise UserError(
                f"{path}:{line_no}:{offset + pos + 1}: expected a cell '(x,y)', got {text[pos : pos + 12]!r}"
            )
        out.append((int(m.group(1)), int(m.group(2)), f"line {line_no}, column {offset + pos + 1}"))
        pos = m.end()
    return out


def _parse_agent_lines(lines: list[str], path: Path) -> list[ParsedPath]:
    paths: dict[int, ParsedPath] = {}
    for k, line in enumerate(lines, start=1):
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        m = _AGENT.match(line)
        if not m:
            raise UserError(f"{path}:{k}:1: expected 'Agent N: (x,y)->(x,y)->…', got {line.strip()[:30]!r}")
        agent = int(m.group(1))
        if agent in paths:
            raise UserError(f"{path}:{k}:1: agent {agent} appears twice")
        p = ParsedPath()
        for t, (x, y, where) in enumerate(_cells_of(line[m.end() :], k, m.end(), "->", path)):
            p.cells.append((x, y))
            p.times.append(t)
            p.where.append(where)
        paths[agent] = p
    return _in_order(paths, path)


def _parse_lacam(lines: list[str], path: Path) -> list[ParsedPath]:
    start = next(k for k, line in enumerate(lines) if line.strip() == "solution=") + 1
    paths: list[ParsedPath] = []
    for k, line in enumerate(lines[start:], start=start + 1):
        if not line.strip():
            continue
        m = re.match(r"\s*(\d{1,7}):", line)
        if not m:
            break  # the log's next key=value section
        t = int(m.group(1))
        cells = _cells_of(line[m.end() :], k, m.end(), ",", path)
        if not paths:
            paths = [ParsedPath() for _ in cells]
        if len(cells) != len(paths):
            raise UserError(f"{path}:{k}:1: {len(cells)} cells at time {t}, {len(paths)} at time 0")
        for p, (x, y, where) in zip(paths, cells):
            p.cells.append((x, y))
            p.times.append(t)
            p.where.append(where)
    return paths


def _parse_csv(text: str, path: Path) -> list[ParsedPath]:
    paths: dict[int, ParsedPath] = {}
    for k, row in enumerate(csv.reader(io.StringIO(text)), start=1):
        if not row or not "".join(row).strip() or row[0].lstrip().startswith("#"):
            continue
        if k == 1 and row[0].strip().lower().startswith("agent"):
            continue  # header
        if (len(row) - 1) % 3 or len(row) < 4:
            raise UserError(f"{path}:{k}:1: expected agent,x,y,t[,x,y,t…], got {len(row)} fields")
        nums = []
        for j, v in enumerate(row):
            if not re.fullmatch(r"\s*-?\d{1,7}\s*", v):
                raise UserError(f"{path}:{k}: field {j + 1} must be an integer, got {v.strip()[:20]!r}")
            nums.append(int(v))
        agent = nums[0]
        if agent in paths:
            raise UserError(f"{path}:{k}:1: agent {agent} appears twice")
        p = ParsedPath()
        for j in range(1, len(nums), 3):
            p.cells.append((nums[j], nums[j + 1]))
            p.times.append(nums[j + 2])
            p.where.append(f"line {k}, field {j + 1}")
        paths[agent] = p
    return _in_order(paths, path)


def _parse_yaml(text: str, path: Path) -> list[ParsedPath]:
    from simplan.safe_yaml import load_yaml_text

    # the scenario files' loader: no aliases (a 2.4 MB file of 200 references to one 150,000-point path
    # took 5.2 GB and 30 s before the cell count refused it), no duplicate agents, nesting bounded
    data = load_yaml_text(text, path)
    if isinstance(data, dict) and isinstance(data.get("schedule"), dict):
        named = data["schedule"]
        keys = []
        for name in named:
            m = re.fullmatch(r"\D*(\d{1,7})", str(name))
            if not m:
                raise UserError(f"{path}: schedule: agent name {str(name)[:30]!r} does not end in its number")
            keys.append((int(m.group(1)), name))
        items = {num: named[name] for num, name in keys}
        if len(items) != len(keys):
            raise UserError(f"{path}: schedule: two agents have the same number")
        raw = [items[k] for k in sorted(items)]
        if sorted(items) != list(range(len(items))):
            raise UserError(f"{path}: schedule: agents must be numbered 0..{len(items) - 1}")
    elif isinstance(data, list):
        raw = data
    else:
        raise UserError(f"{path}: expected 'schedule: {{agent0: [{{x, y, t}}, …]}}' or a list of paths")
    paths = []
    for i, points in enumerate(raw):
        if not isinstance(points, list) or not points:
            raise UserError(f"{path}: agent {i}: expected a non-empty list of points")
        p = ParsedPath()
        for k, pt in enumerate(points):
            if isinstance(pt, dict) and set(pt) == {"x", "y", "t"}:
                vals = (pt["x"], pt["y"], pt["t"])
            elif isinstance(pt, list) and len(pt) == 3:
                vals = tuple(pt)
            else:
                raise UserError(f"{path}: agent {i} point {k}: expected {{x, y, t}} or [x, y, t]")
            if any(isinstance(v, bool) or not isinstance(v, int) for v in vals):
                raise UserError(f"{path}: agent {i} point {k}: x, y and t must be integers, got {list(vals)}")
            p.cells.append((vals[0], vals[1]))
            p.times.append(vals[2])
            p.where.append(f"agent {i} point {k}")
        paths.append(p)
    return paths


def _in_order(paths: dict[int, ParsedPath], path: Path) -> list[ParsedPath]:
    if sorted(paths) != list(range(len(paths))):
        missing = min(set(range(len(paths) + 1)) - set(paths))
        raise UserError(f"{path}: agents must be numbered 0..{len(paths) - 1}; agent {missing} is missing")
    return [paths[i] for i in range(len(paths))]


def read_solution_paths(path: str | Path) -> list[ParsedPath]:
    path = Path(path)
    lines = read_text_lines(path, "solution")
    if path.suffix.lower() in (".yaml", ".yml"):
        paths = _parse_yaml("\n".join(lines), path)
    elif path.suffix.lower() == ".csv":
        paths = _parse_csv("\n".join(lines), path)
    elif any(line.strip() == "solution=" for line in lines):
        paths = _parse_lacam(lines, path)
    else:
        paths = _parse_agent_lines(lines, path)
    if not paths:
        raise UserError(f"{path}: no agent paths found")
    total = sum(len(p.cells) for p in paths)
    if total > MAX_POINTS:
        raise UserError(f"{path}: {total} cells in all, more than {MAX_POINTS}")
    return paths


# ---------------------------------------------------------------- checking


def _timeline(p: ParsedPath, i: int, src: str) -> tuple[np.ndarray, list[str]]:
    """Cells per step 0..t_last, waits filled in where times skip."""
    if not p.cells:
        raise UserError(f"{src}: agent {i} has an empty path")
    if p.times[0] != 0:
        raise UserError(f"{src}: agent {i} ({p.where[0]}): path starts at time {p.times[0]}, not 0")
    for k in range(1, len(p.times)):
        if p.times[k] <= p.times[k - 1]:
            raise UserError(f"{src}: agent {i} ({p.where[k]}): time {p.times[k]} does not increase")
    if p.times[-1] > MAX_STEPS:
        raise UserError(f"{src}: agent {i}: time {p.times[-1]} is beyond {MAX_STEPS} steps")
    idx = np.searchsorted(np.asarray(p.times), np.arange(p.times[-1] + 1), side="right") - 1
    return np.asarray(p.cells, int)[idx], [p.where[j] for j in idx]


def check_solution(raw: list[ParsedPath], grid: GridMap, tasks: list[Task], source: str) -> GridSolution:
    """Validate parsed paths against the map and the first len(tasks) tasks (see the module doc)."""
    if len(raw) != len(tasks):
        raise UserError(f"{source}: {len(raw)} agent paths for {len(tasks)} tasks (use --agents {len(raw)})")
    paths = []
    for i, (p, task) in enumerate(zip(raw, tasks)):
        cells, where = _timeline(p, i, source)
        for k, (x, y) in enumerate(cells):
            if not grid.is_free(int(x), int(y)):
                what = (
                    "off the map" if not (0 <= x < grid.width and 0 <= y < grid.height) else "a blocked cell"
                )
                raise UserError(f"{source}: agent {i} ({where[k]}): ({x},{y}) at step {k} is {what}")
        if tuple(cells[0]) != task.start:
            raise UserError(
                f"{source}: agent {i} ({where[0]}): starts at {tuple(map(int, cells[0]))}, its task's start is {task.start}"
            )
        steps = np.abs(np.diff(cells, axis=0)).sum(axis=1)
        bad = np.flatnonzero(steps > 1)
        if len(bad):
            k = int(bad[0]) + 1
            raise UserError(
                f"{source}: agent {i} ({where[k]}): moves from {tuple(map(int, cells[k - 1]))} to "
                f"{tuple(map(int, cells[k]))} at step {k}; a grid step goes to one of the 4 neighbours or waits"
            )
        if tuple(cells[-1]) != task.goal:
            raise UserError(
                f"{source}: agent {i} ({where[-1]}): ends at {tuple(map(int, cells[-1]))}, its task's goal is {task.goal}"
            )
        paths.append(cells)
    longest = max(len(c) for c in paths)
    padded = tuple(i for i, c in enumerate(paths) if len(c) < longest)
    return GridSolution(paths=tuple(paths), source=source, padded=padded)


def grid_conflicts(cells: np.ndarray, limit: int = 20) -> dict:
    """Vertex conflicts (two agents in one cell at one step) and swaps (two agents trading cells in one
    step) of padded cells (N, T, 2); the first `limit` of each kind, and their counts."""
    n, steps, _ = cells.shape
    key = cells[..., 0].astype(np.int64) * 1_000_003 + cells[..., 1]  # (N, T) one integer per cell
    vertex, swap = [], []
    for t in range(steps):
        order = np.argsort(key[:, t], kind="stable")
        same = np.flatnonzero(np.diff(key[order, t]) == 0)
        vertex += [(int(order[s]), int(order[s + 1]), t) for s in same]
        if t:
            moved = np.flatnonzero(key[:, t] != key[:, t - 1])
            came_from = {int(key[a, t - 1]): a for a in moved}
            for a in moved:
                b = came_from.get(int(key[a, t]))
                if b is not None and b > a and key[b, t] == key[a, t - 1]:
                    swap.append((int(a), int(b), t))
    as_dicts = [{"agents": [a, b], "step": t, "cell": cells[a, t].tolist()} for a, b, t in vertex[:limit]]
    swaps = [{"agents": [a, b], "step": t} for a, b, t in swap[:limit]]
    return {"vertex": len(vertex), "swap": len(swap), "first_vertex": as_dicts, "first_swap": swaps}


# ---------------------------------------------------------------- to a Plan and back


def solution_plan(solution: GridSolution, frame, step_s: float) -> Plan:
    """The grid solution on the map's metres: waypoint k at cell centres, `step_s` seconds per step."""
    lo, hi = PLAN_DT_RANGE
    if not (np.isfinite(step_s) and lo <= step_s <= hi):
        raise UserError(f"--step-seconds {step_s}: must be between {lo} and {hi} s")
    cells = solution.padded_cells()
    if cells.shape[1] == 1:  # every agent already at its goal: one wait step (a plan has at least 2 waypoints)
        cells = np.repeat(cells, 2, axis=1)
    info = {
        "planner": f"grid solution {Path(solution.source).name}",
        "grid_solution": {
            "file": str(solution.source),
            "agents": len(solution.paths),
            "makespan_steps": solution.makespan,
            "sum_of_costs_steps": int(sum(_cost(p) for p in solution.paths)),
            "step_seconds": step_s,
            "cell_m": frame.cell,
            "padded_agents": list(solution.padded),
            "padding": "agents whose path is shorter than the makespan wait at their goal",
            "conflicts": grid_conflicts(cells),
        },
    }
    return Plan(positions=frame.centres(cells), dt=step_s, info=info, arrays={"grid_cells": cells})


def _cost(p: np.ndarray) -> int:
    """Steps until the agent reaches its goal for good (the usual sum-of-costs term)."""
    moved = np.flatnonzero(np.any(p != p[-1], axis=1))
    return int(moved[-1]) + 1 if len(moved) else 0


def format_solution(plan: Plan, frame) -> str:
    """`Agent i:(x,y)->…` text of a plan whose every waypoint is a cell centre, one step apart."""
    cells = frame.cells(plan.positions, tolerance=1e-6 * max(1.0, frame.cell))
    if cells is None:
        raise UserError(
            "plan is not grid-aligned (a waypoint is not at a cell centre); cannot write it as a grid solution"
        )
    if np.abs(np.diff(cells, axis=1)).sum(axis=-1).max(initial=0) > 1:
        raise UserError("plan moves more than one cell between waypoints; cannot write it as a grid solution")
    return "".join(
        f"Agent {i}:" + "".join(f"({x},{y})->" for x, y in agent) + "\n"
        for i, agent in enumerate(cells.tolist())
    )
