"""MovingAI benchmark files: `.map` grids and `.scen` task lists (https://movingai.com/benchmarks/formats.html).

`.map`:  `type octile`, `height H`, `width W`, `map`, then H rows of W characters:
         passable `.` `G` `S`; blocked `@` `O` `T` `W` (`S` swamp and `W` water follow the format page:
         swamp is passable, water is not for ground robots).
`.scen`: `version 1` (or `version 1.0`), then one task a line, tab or space separated:
         bucket, map file, map width, map height, start x, start y, goal x, goal y, optimal length.
         x is the column, y the row (row 0 = the map's first line).

Readers are strict: every problem is a one-line UserError naming the file, line and column. Sizes are
bounded before anything is allocated; text from the files is only ever compared, never used as a path.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path, PureWindowsPath

import numpy as np

from simplan.errors import UserError
from simplan.limits import FILE_MAX_BYTES, GRID_SIDE_MAX, GRID_TASKS_MAX, check_path, short

PASSABLE = frozenset(".GS")
BLOCKED = frozenset("@OTW")
MAX_SIDE = GRID_SIDE_MAX
MAX_TASKS = GRID_TASKS_MAX


@dataclass(frozen=True, eq=False)
class GridMap:
    """A MovingAI grid: blocked[row, col] is True where a robot may not be."""

    name: str  # the file's name, e.g. room-32-32-4.map (what .scen lines refer to)
    blocked: np.ndarray  # (H, W) bool

    @property
    def height(self) -> int:
        return self.blocked.shape[0]

    @property
    def width(self) -> int:
        return self.blocked.shape[1]

    def is_free(self, x: int, y: int) -> bool:
        return 0 <= x < self.width and 0 <= y < self.height and not self.blocked[y, x]


@dataclass(frozen=True)
class Task:
    """One .scen line: an agent's start and goal cell (x = column, y = row)."""

    start: tuple[int, int]
    goal: tuple[int, int]
    bucket: int = 0
    optimal_length: float = 0.0


def read_text_lines(path: Path, what: str) -> list[str]:
    path = check_path(path, f"{what} file")
    if not path.is_file():
        raise UserError(f"{what} file not found: {short(path)}")
    size = path.stat().st_size
    if size > FILE_MAX_BYTES:
        raise UserError(f"{path}: {size} bytes, more than the {FILE_MAX_BYTES} a {what} file may have")
    bom = b"\xef\xbb\xbf"  # UTF-8's byte-order mark, which Windows editors and Excel's "CSV UTF-8" write
    try:
        raw = path.read_bytes()
        text = raw.removeprefix(bom).decode("ascii")  # (a YAML scenario with one was read; these were refused)
    except UnicodeDecodeError as e:
        raise UserError(f"{path}: not an ASCII {what} file (byte {e.start + len(bom) * raw.startswith(bom)})") from None
    except OSError as e:
        raise UserError(f"cannot read {what} file {path}: {e.strerror}") from None
    return text.replace("\r\n", "\n").replace("\r", "\n").split("\n")


def _header_int(lines: list[str], i: int, key: str, path: Path) -> int:
    line = lines[i].strip() if i < len(lines) else ""
    m = re.fullmatch(rf"{key}\s+(\d{{1,6}})", line)
    if not m:
        raise UserError(f"{path}:{i + 1}:1: expected '{key} N', got {line[:40]!r}")
    n = int(m.group(1))
    if not 1 <= n <= MAX_SIDE:
        raise UserError(f"{path}:{i + 1}: {key} {n} is outside 1..{MAX_SIDE}")
    return n


def parse_map(lines: list[str], path: Path) -> GridMap:
    """Grid of a .map file's lines (see the module doc); `path` names the file in errors."""
    first = lines[0].strip() if lines else ""
    if not re.fullmatch(r"type\s+\S+", first):
        raise UserError(f"{path}:1:1: expected 'type octile', got {first[:40]!r}")
    height = _header_int(lines, 1, "height", path)
    width = _header_int(lines, 2, "width", path)
    if len(lines) < 4 or lines[3].strip() != "map":
        got = lines[3].strip()[:40] if len(lines) > 3 else ""
        raise UserError(f"{path}:4:1: expected 'map', got {got!r}")
    rows = lines[4 : 4 + height]
    trailing = [k for k, line in enumerate(lines[4 + height :], start=5 + height) if line.strip()]
    if len(rows) < height or not rows[-1]:
        raise UserError(f"{path}: height {height} but only {sum(1 for r in rows if r)} map rows")
    if trailing:
        raise UserError(f"{path}:{trailing[0]}:1: more map rows than height {height}")
    allowed = PASSABLE | BLOCKED
    for r, row in enumerate(rows):
        if len(row) != width:
            raise UserError(
                f"{path}:{r + 5}:{min(len(row), width) + 1}: row has {len(row)} cells, width is {width}"
            )
        if not set(row) <= allowed:
            c = next(c for c, ch in enumerate(row) if ch not in allowed)
            raise UserError(
                f"{path}:{r + 5}:{c + 1}: unknown map character {row[c]!r} "
                f"(passable {''.join(sorted(PASSABLE))}, blocked {''.join(sorted(BLOCKED))})"
            )
    codes = np.frombuffer("".join(rows).encode("ascii"), np.uint8).reshape(height, width)
    blocked = np.isin(codes, np.frombuffer("".join(sorted(BLOCKED)).encode("ascii"), np.uint8))
    return GridMap(name=path.name, blocked=blocked)


def read_map(path: str | Path) -> GridMap:
    path = Path(path)
    return parse_map(read_text_lines(path, "map"), path)


def read_scen(path: str | Path, grid: GridMap, limit: int | None = None) -> list[Task]:
    """The tasks of a .scen file for `grid`, in file order (the first N are a benchmark's N agents).

    Every task must name `grid`'s file and size, and start and end on free cells of it.
    `limit`: read only this many tasks (the rest of the file is not checked)."""
    path = Path(path)
    lines = read_text_lines(path, "scenario")
    head = lines[0].strip() if lines else ""
    if not re.fullmatch(r"version\s+1(\.0)?", head):
        raise UserError(f"{path}:1:1: expected 'version 1', got {head[:40]!r}")
    tasks: list[Task] = []
    for k, line in enumerate(lines[1:], start=2):
        if limit is not None and len(tasks) >= limit:
            break
        if not line.strip():
            continue
        if len(tasks) >= MAX_TASKS:
            raise UserError(f"{path}:{k}: more than {MAX_TASKS} tasks")
        tasks.append(_parse_task(line, k, path, grid))
    return tasks


_SCEN_FIELDS = ("bucket", "map", "width", "height", "start x", "start y", "goal x", "goal y", "length")


def _parse_task(line: str, k: int, path: Path, grid: GridMap) -> Task:
    fields = line.split("\t") if "\t" in line else line.split()
    fields = [f.strip() for f in fields]
    cols = np.cumsum([0] + [len(f) + 1 for f in fields])  # 1-based column of each field, roughly
    if len(fields) != 9:
        raise UserError(f"{path}:{k}:1: expected 9 fields ({', '.join(_SCEN_FIELDS)}), got {len(fields)}")
    if PureWindowsPath(fields[1]).name != grid.name:  # a .scen made on Windows may name C:\maps\room.map
        # (PureWindowsPath splits at both / and \, Path.name kept the whole Windows path)
        raise UserError(f"{path}:{k}:{cols[1] + 1}: task names map {fields[1][:60]!r}, not {grid.name!r}")
    ints = []
    for j in (0, 2, 3, 4, 5, 6, 7):
        if not re.fullmatch(r"-?\d{1,7}", fields[j]):
            raise UserError(
                f"{path}:{k}:{cols[j] + 1}: {_SCEN_FIELDS[j]} must be an integer, got {fields[j][:20]!r}"
            )
        ints.append(int(fields[j]))
    bucket, w, h, sx, sy, gx, gy = ints
    if (w, h) != (grid.width, grid.height):
        raise UserError(
            f"{path}:{k}:{cols[2] + 1}: task says the map is {w} × {h}, it is {grid.width} × {grid.height}"
        )
    try:
        length = float(fields[8])
    except ValueError:
        length = math.nan
    if not math.isfinite(length) or length < 0:
        raise UserError(
            f"{path}:{k}:{cols[8] + 1}: optimal length must be a number ≥ 0, got {fields[8][:20]!r}"
        )
    for label, (x, y), j in (("start", (sx, sy), 4), ("goal", (gx, gy), 6)):
        if not (0 <= x < grid.width and 0 <= y < grid.height):
            raise UserError(
                f"{path}:{k}:{cols[j] + 1}: {label} ({x},{y}) is off the {grid.width} × {grid.height} map"
            )
        if grid.blocked[y, x]:
            raise UserError(f"{path}:{k}:{cols[j] + 1}: {label} ({x},{y}) is a blocked cell of {grid.name}")
    return Task(start=(sx, sy), goal=(gx, gy), bucket=bucket, optimal_length=length)


# ---------------------------------------------------------------- writing


def format_map(grid: GridMap) -> str:
    """A .map file's text: `@` blocked, `.` free."""
    rows = ["".join("@" if b else "." for b in row) for row in grid.blocked]
    return "\n".join(["type octile", f"height {grid.height}", f"width {grid.width}", "map", *rows]) + "\n"


def format_scen(tasks: list[Task], grid: GridMap) -> str:
    """A .scen file's text for `tasks` on `grid` (optimal length as given, 0 when unknown)."""
    lines = ["version 1"]
    for t in tasks:
        lines.append(
            "\t".join(map(str, (t.bucket, grid.name, grid.width, grid.height, *t.start, *t.goal)))
            + f"\t{t.optimal_length:.8f}"
        )
    return "\n".join(lines) + "\n"
