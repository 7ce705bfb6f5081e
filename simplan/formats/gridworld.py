"""A MovingAI grid map as a simplan Scenario, and the frame that converts cells ↔ metres.

Cells are squares of side `cell` metres. Cell (x, y) = (column, row) has its centre at
    X = (x + ½)·cell,   Y = (H − y − ½)·cell
so x points east and y points NORTH (up the page): row 0, the map file's first line, is the top edge,
and the map's lower-left corner is the world origin. Blocked cells become few axis-aligned boxes whose
union is exactly the blocked cells (`blocked_rectangles`); the map's border is a wall one cell thick
just outside it, merged with the blocked cells into the same boxes.

Default cell size: a valid grid solution brings two robots closest when one follows the other round a
corner (A leaves a cell as B enters it at right angles): their centres are then √2/2·cell apart at
mid-step. The default is the smallest cell, on a 5 cm grid, in which that is still 2r + margin:
    cell = ⌈√2·(2r + margin) / 5 cm⌉·5 cm      (r = 0.3 m, margin 0.1 m → 1.0 m)
which also leaves every robot at a cell centre (cell/2 − r) from the walls of its cell.

Smallest cell: a robot at a cell centre beside a wall is cell/2 from it, and every plan must keep
r + the plan check's margin (simplan.feasibility.MARGINS.check) from obstacles, so `--cell` must be at
least 2·(r + check margin) (0.70 m at r = 0.3); smaller cells are refused before anything is planned.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np

from simplan.errors import UserError
from simplan.feasibility import MARGINS, clearance
from simplan.formats.movingai import GridMap, Task, read_map, read_scen
from simplan.geometry import Box
from simplan.grid_frame import GridFrame
from simplan.limits import GRID_BOXES_MAX, NAME_MAX, PLAN_STEP_MAX, ROBOTS_MAX, SIM_SECONDS_MAX, short
from simplan.scenario import Scenario, validate_layout

GRID_MARGIN_M = 0.1  # clearance kept between two robots in the tightest legal grid move (corner follow)


def default_cell_size(robot_radius: float, margin: float = GRID_MARGIN_M) -> float:
    """See the module doc: the smallest 5 cm multiple with √2/2·cell ≥ 2r + margin."""
    return math.ceil(round(math.sqrt(2.0) * (2 * robot_radius + margin) / 0.05, 6)) * 0.05


def smallest_cell_size(robot_radius: float) -> float:
    """See the module doc: a robot at a cell centre beside a wall keeps the plan check's clearance."""
    return 2.0 * clearance(robot_radius, MARGINS.check)


def blocked_rectangles(blocked: np.ndarray, limit: int | None = None) -> list[tuple[int, int, int, int]]:
    """Disjoint rectangles (row, col, rows, cols) whose union is exactly the True cells of `blocked`.

    Greedy: at the first uncovered blocked cell in reading order take the longest run to the right, then
    grow it down while the whole run stays blocked and uncovered. Done along rows and along columns;
    the shorter list wins (corridor maps merge better one way or the other). `limit`: each pass stops
    after limit + 1 rectangles, so a result longer than `limit` means "more than limit" (the work stays
    bounded on a checkerboard of millions of cells)."""
    by_rows = _greedy_rectangles(np.asarray(blocked, bool), limit)
    by_cols = [(c, r, w, h) for r, c, h, w in _greedy_rectangles(np.asarray(blocked, bool).T, limit)]
    return by_rows if len(by_rows) <= len(by_cols) else by_cols


def _greedy_rectangles(blocked: np.ndarray, limit: int | None = None) -> list[tuple[int, int, int, int]]:
    left = blocked.copy()
    height, width = left.shape
    rects = []
    for r in range(height):
        row = left[r]
        c = 0
        while True:
            free_after = np.flatnonzero(row[c:])
            if not len(free_after):
                break
            c0 = c + int(free_after[0])
            stop = np.flatnonzero(~row[c0:])
            c1 = c0 + (int(stop[0]) if len(stop) else width - c0)
            r1 = r + 1
            while r1 < height and left[r1, c0:c1].all():
                r1 += 1
            left[r:r1, c0:c1] = False
            rects.append((r, c0, r1 - r, c1 - c0))
            if limit is not None and len(rects) > limit:
                return rects
            c = c1
    return rects


def grid_boxes(grid: GridMap, cell: float) -> tuple[Box, ...]:
    """The map's blocked cells and a one-cell wall ring just outside the map, merged into exact boxes.

    The ring is merged with the cells (not added as four separate walls), so a map whose edge is
    already blocked (warehouses) needs no extra boxes for its border."""
    h = grid.height
    ring = np.pad(grid.blocked, 1, constant_values=True)
    rects = blocked_rectangles(ring, limit=GRID_BOXES_MAX)
    if len(rects) > GRID_BOXES_MAX:
        raise UserError(
            f"{grid.name}: its blocked cells make more than {GRID_BOXES_MAX} boxes (obstacles in MuJoCo, the "
            "plan check and the pictures); simplify the map or crop it"
        )
    boxes = []
    for r, c, nr, nc in rects:  # padded (r, c) is map row r − 1, column c − 1
        centre = ((c - 1 + nc / 2) * cell, (h - (r - 1) - nr / 2) * cell)
        boxes.append(Box(center=centre, size=(nc * cell, nr * cell)))
    return tuple(boxes)


def blocked_cells_of(scenario: Scenario) -> np.ndarray:
    """(H, W) bool: the cells a grid scenario's boxes cover (the boxes are unions of whole cells, so
    rounding their edges to the cell grid is exact; the border ring falls outside and is clipped)."""
    frame = scenario.grid
    h, cell = frame.height, frame.cell
    blocked = np.zeros((frame.height, frame.width), bool)
    for o in scenario.obstacles:
        if not isinstance(o, Box) or o.yaw != 0.0:
            raise UserError(f"{scenario.name}: a grid scenario's obstacles must be axis-aligned boxes")
        (cx, cy), (sx, sy) = o.center, o.size
        c0, c1 = round((cx - sx / 2) / cell), round((cx + sx / 2) / cell)
        r0, r1 = round(h - (cy + sy / 2) / cell), round(h - (cy - sy / 2) / cell)
        blocked[max(r0, 0) : max(r1, 0), max(c0, 0) : max(c1, 0)] = True
    return blocked


def grid_scenario(
    grid: GridMap,
    tasks: list[Task],
    *,
    cell: float | None = None,
    robot_radius: float = 0.3,
    name: str | None = None,
    scen_name: str | None = None,
) -> Scenario:
    """Scenario of `tasks` on `grid`: starts and goals at cell centres, blocked cells and border as boxes."""
    if not tasks:
        raise UserError(f"{grid.name}: no tasks to turn into robots")
    if len(tasks) > ROBOTS_MAX:  # a .scen holds up to GRID_TASKS_MAX tasks; a scenario as many robots as YAML's
        raise UserError(
            f"{scen_name or grid.name}: more than {ROBOTS_MAX} tasks, and a scenario has at most {ROBOTS_MAX} "
            "robots; use --agents N (the first N tasks)"
        )
    if cell is None:
        cell = default_cell_size(robot_radius)
    smallest = smallest_cell_size(robot_radius)
    if not (math.isfinite(cell) and cell >= smallest):
        raise UserError(
            f"--cell {cell:g}: too small, the smallest that works is {math.ceil(smallest * 1000 - 1e-6) / 1000:g} m = 2·(robot_radius "
            f"{robot_radius:g} + check margin {MARGINS.check:g}) (a robot at a cell centre beside a wall would "
            f"be closer to it than the plan check allows); default {default_cell_size(robot_radius):.2f} m"
        )
    if cell > PLAN_STEP_MAX:  # one grid step is one plan step, and a plan may not jump farther
        raise UserError(f"--cell {cell:g}: at most {PLAN_STEP_MAX:g} m (one grid step is one plan step)")
    for label in ("start", "goal"):
        seen: dict[tuple[int, int], int] = {}
        for i, t in enumerate(tasks):
            p = getattr(t, label)
            if p in seen:
                raise UserError(
                    f"{scen_name or grid.name}: agents {seen[p]} and {i} share the {label} cell {p}"
                )
            seen[p] = i
    frame = GridFrame(grid.name, grid.width, grid.height, float(cell), scen_name, len(tasks))
    # the name comes from file names, which may hold control characters (an ANSI escape reached the
    # terminal as is): printable, bounded, like a YAML scenario's name
    name = "".join(c if c.isprintable() else "_" for c in (name or Path(grid.name).stem))[:NAME_MAX] or "grid"
    scenario = Scenario(
        name=name,
        starts=frame.centres([t.start for t in tasks]),
        goals=frame.centres([t.goal for t in tasks]),
        robot_radius=robot_radius,
        obstacles=grid_boxes(grid, float(cell)),
        grid=frame,
    )
    validate_layout(scenario, scenario.name)
    far = np.linalg.norm(scenario.goals - scenario.starts, axis=1)
    i = int(np.argmax(far))
    if far[i] / scenario.limits.v_max > SIM_SECONDS_MAX:  # no plan of it could be executed: refuse before planning
        raise UserError(
            f"{scen_name or grid.name}: agent {i} is {far[i]:.4g} m from its goal as the crow flies, more than "
            f"{SIM_SECONDS_MAX:g} s at v_max {scenario.limits.v_max:g} m/s (the longest execution); use a smaller --cell"
        )
    return scenario


def load_map_problem(
    map_path: str | Path,
    scen_path: str | Path,
    agents: int | None = None,
    *,
    cell: float | None = None,
    robot_radius: float = 0.3,
) -> tuple[GridMap, list[Task], Scenario]:
    """The first `agents` tasks of a .scen file on its .map (all tasks when None): grid, tasks, Scenario."""
    if agents is not None and not 1 <= agents <= ROBOTS_MAX:
        raise UserError(f"--agents {agents}: must be 1..{ROBOTS_MAX} (robots in one scenario)")
    grid = read_map(map_path)
    tasks = read_scen(scen_path, grid, limit=agents if agents is not None else ROBOTS_MAX + 1)
    if agents is not None and len(tasks) < agents:
        raise UserError(f"--agents {agents}: {Path(scen_path).name} has only {len(tasks)} tasks")
    scen = Path(scen_path).name
    name = f"{Path(grid.name).stem}@{Path(scen).stem}:{len(tasks)}"
    scenario = grid_scenario(grid, tasks, cell=cell, robot_radius=robot_radius, name=name, scen_name=scen)
    return grid, tasks, scenario


def load_map_scenario(map_path, scen_path, agents=None, *, cell=None, robot_radius=0.3) -> Scenario:
    """`load_map_problem`'s Scenario alone (the Python loader behind `simplan run MAP.map --scen …`)."""
    return load_map_problem(map_path, scen_path, agents, cell=cell, robot_radius=robot_radius)[2]


def grid_problem_of(scenario: Scenario) -> tuple[GridMap, list[Task]]:
    """The grid and tasks a grid scenario was made from, recovered from its boxes and cell centres."""
    frame = scenario.grid
    if frame is None:
        raise UserError(f"{scenario.name}: not a grid map scenario (give MAP.map --scen FILE.scen)")
    starts, goals = frame.cells(scenario.starts), frame.cells(scenario.goals)
    if starts is None or goals is None:
        raise UserError(f"{scenario.name}: starts and goals are not all at cell centres")
    grid = GridMap(frame.map_name, blocked_cells_of(scenario))
    # a saved scenario YAML's robots may have been moved off the map or onto a box (a .scen's tasks are
    # checked like this when read): the grid planners index the map with these cells
    for label, cells in (("start", starts), ("goal", goals)):
        for i, (x, y) in enumerate(cells.tolist()):
            if not (0 <= x < grid.width and 0 <= y < grid.height):
                raise UserError(
                    f"{scenario.name}: robot {i}'s {label} cell ({x},{y}) is off the {grid.width} × {grid.height} map"
                )
            if grid.blocked[y, x]:
                raise UserError(f"{scenario.name}: robot {i}'s {label} cell ({x},{y}) is blocked")
    return grid, [Task(tuple(s), tuple(g)) for s, g in zip(starts.tolist(), goals.tolist())]


# MAP.map@SCEN.scen:N[:cell=C] — one token (no commas), so it fits `simplan bench --scenarios a,b`.
# Suffixes in any case (B.MAP@B.SCEN:1: files from Windows tools), as a .YAML scenario is read too.
_SPEC = re.compile(
    r"^(?P<map>[^@]+\.map)@(?P<scen>[^@]+\.scen):(?P<n>\d{1,6})(?::cell=(?P<cell>[0-9.]+))?$", re.IGNORECASE
)


def is_map_spec(spec: str) -> bool:
    low = spec.lower()
    return low.endswith(".map") or ".map@" in low


def load_map_spec(spec: str) -> Scenario:
    """`room.map@room-random-1.scen:8` or `...:8:cell=1.5`: a map scenario in one token."""
    m = _SPEC.match(spec)
    if not m:
        raise UserError(
            f"map scenario {short(spec)}: expected MAP.map@SCEN.scen:AGENTS[:cell=METRES], "
            "e.g. room-32-32-4.map@room-32-32-4-random-1.scen:8"
        )
    cell = m.group("cell")
    try:
        cell_m = float(cell) if cell is not None else None
    except ValueError:
        raise UserError(f"map scenario {short(spec)}: cell={short(cell)} is not a number") from None
    return load_map_scenario(m.group("map"), m.group("scen"), int(m.group("n")), cell=cell_m)


def map_scenario_to_files(scenario: Scenario) -> tuple[str, str]:
    """A grid scenario back as MovingAI text: (.map, .scen) — for other tools to read what simplan ran."""
    from simplan.formats.movingai import format_map, format_scen

    grid, tasks = grid_problem_of(scenario)
    return format_map(grid), format_scen(tasks, grid)
