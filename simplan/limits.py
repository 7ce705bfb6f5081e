"""Bounds on every input, stated once (docs/input-contract.md explains each).

Anything outside them is refused with a one-line UserError before any allocation or simulation. They
are generous for real use and small enough that the worst accepted input stays within seconds and
about 2 GiB: each bound says what it protects.
"""

from __future__ import annotations

# ---- geometry (metres)
COORD_MAX = 500.0  # |x|, |y| of any start, goal, obstacle centre or plan waypoint
ARENA_MAX = 120.0  # side of the box around starts, goals and obstacles: grid planners (A* at 0.05 m
#                    cells, the default planner's prior among obstacles) allocate side² / 0.05² cells
RADIUS_MIN, RADIUS_MAX = 0.01, 10.0  # robot radius (contact geometry and margins are scaled by it)
SIZE_MIN = 0.01  # smallest obstacle radius or box side; the largest is ARENA_MAX
ANGLE_MAX = 1000.0  # |yaw| in radians (any angle is a few turns; beyond is a typo)

# ---- kinematic limits (scenario `limits:`; ruckig plans to them, steps scale as 1 / v_max)
V_MAX_RANGE = (0.05, 50.0)  # m/s: 0.05 m/s crosses the largest arena in 40 min of sim time
A_MAX_RANGE = (0.05, 500.0)  # m/s²
J_MAX_RANGE = (0.05, 5000.0)  # m/s³
PUSH_MAX = 100.0  # m/s: |dv| of a push event (MuJoCo stays stable; more is not a disturbance)

# ---- counts
ROBOTS_MAX = 256  # pairwise checks are N²·T; the largest team benchmarked is 32 (docs/RESULTS.md)
ROBOTS_WARN = 100  # above this a run says on stderr that it is outside the measured range (e-blocks-100)
OBSTACLES_MAX = 1000  # MuJoCo geoms and SDF terms per query point
EVENTS_MAX = 1000
NAME_MAX = 200  # characters of a scenario name (it is data: printed and stored, never markup or path)
FILE_MAX_BYTES = 4 * 1024 * 1024  # a scenario file or a weights record is read only up to this size
NAME_BYTES_MAX = 255  # bytes of one component of a path the user names (Linux NAME_MAX): longer ones make
#                       the OS raise ENAMETOOLONG from every exists()/open(), not answer "no such file"
PATH_BYTES_MAX = 4095  # bytes of a whole path (PATH_MAX less the NUL)

# ---- grid maps (MovingAI .map/.scen, grid solutions)
GRID_SIDE_MAX = 4096  # cells per map side (the largest MovingAI MAPF map, orz900d, is 1491 × 656)
GRID_TASKS_MAX = 100_000  # lines of a .scen file read (benchmark files have at most a few thousand)
GRID_BOXES_MAX = 50_000  # boxes a map's blocked cells merge into (Berlin_1_256: 1158): each is a MuJoCo geom,
#                          a term of the plan check and a patch in the pictures (~0.45 ms and ~15 kB each in
#                          `simplan execute`); a 2000 × 2000 checkerboard, within the file cap, made 2 M
# Grid maps may span more than ARENA_MAX (a 256 × 256 map at 0.7 m cells is 179 m), so the planners' own
# grids are bounded where they are made, before anything is allocated:
PLANNING_GRID_CELLS_MAX = 25_000_000  # cells of one continuous-space planning grid (float64 SDF: 200 MB)
SEARCH_GRID_CELLS_MAX = 1_500_000  # prioritized-astar's grid: per-cell move lists in Python, ~1.4 kB a cell
SPACETIME_BYTES_MAX = 2 * 1024**3  # prioritized-astar's space-time reservation tables, all steps together
GRID_SEARCH_STATES_MAX = 2_000_000  # (cell, step) states one agent's space-time A* in grid-prioritized may
#                                    expand (~240 B each in Python: 0.5 GB, ~45 s): an agent shut out by an
#                                    earlier one parked in a door searched every cell of its side × every step

# ---- time
EVENT_TIME_MAX = 3600.0  # s
PLAN_DT_RANGE = (1e-3, 10.0)  # s between plan waypoints
PLAN_STEP_MAX = 50.0  # m between two consecutive waypoints of one robot (a jump, not a motion)
WAYPOINTS_MAX = 100_000  # per robot
PLAN_POINTS_MAX = 5_000_000  # robots × waypoints of one plan (80 MB of float64 positions)
SIM_SECONDS_MAX = 3600.0  # timed duration of one execution
SIM_SAMPLES_MAX = 20_000_000  # robots × control steps recorded (100 Hz): ~640 MB of positions + refs

# ---- seeds and options
SEED_MAX = 2**32 - 1  # numpy and torch both take it; seeds are ≥ 0
SEEDS_MAX = 10_000  # seeds in one bench
VARIANTS_MAX = 1000  # planner variants in one bench (a|b|c sweeps multiply: each variant is a planner
#                      built to check its options, and a row of the table)
BENCH_CELLS_MAX = 100_000  # scenarios × variants × seeds of one bench (a cell file each; 1000 variants ×
#                            10,000 seeds would be 10 M cell paths in memory before the first ran)
REPR_MAX = 60  # characters of a value quoted in an error message


def short(value, limit: int = REPR_MAX) -> str:
    """A value as an error message quotes it, cut to `limit` characters (never an unbounded value):
    paths and strings as their text, anything else as its repr."""
    from pathlib import PurePath

    try:
        text = str(value) if isinstance(value, PurePath) else repr(value)
    except Exception:  # repr can fail (ints of over 4300 digits raise ValueError)
        text = f"<{type(value).__name__}>"
    return text if len(text) <= limit else text[: limit - 1] + "…"


def check_path(path, what: str):
    """`path` as a Path, or a one-line UserError if no file system could hold that name (a component over
    NAME_BYTES_MAX bytes, the whole over PATH_BYTES_MAX, a NUL): checked before exists()/open(), which raise
    OSError or ValueError for such names instead of answering."""
    import os
    from pathlib import Path

    from simplan.errors import UserError

    if not isinstance(path, (str, os.PathLike)):  # run.save(None) wrote a folder named 'None'; plot(5) a TypeError
        raise UserError(f"{what}: expected a file or folder name, got {short(path)}")
    p = Path(path)
    raw = str(p).encode("utf-8", "surrogateescape")
    if b"\0" in raw:
        raise UserError(f"{what} {short(p)}: a path may not contain a NUL character")
    if len(raw) > PATH_BYTES_MAX:
        raise UserError(f"{what} {short(p)}: path of {len(raw)} bytes, at most {PATH_BYTES_MAX}")
    for part in p.parts:
        n = len(part.encode("utf-8", "surrogateescape"))
        if n > NAME_BYTES_MAX:
            raise UserError(f"{what} {short(p)}: a file or folder name of {n} bytes, at most {NAME_BYTES_MAX}")
    return p


def one_line(message: str, limit: int = 500) -> str:
    """A message as one printable line of at most `limit` characters (argv and file contents can hold
    newlines and control characters; the contract is one line on stderr)."""
    text = "".join(c if c.isprintable() else repr(c)[1:-1] for c in message[: 4 * limit])
    return text if len(text) <= limit else text[: limit - 1] + "…"
