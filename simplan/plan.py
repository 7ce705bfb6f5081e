"""Plans: N robot paths of T waypoints in world metres, dt seconds apart, plus their file format and metrics.

A plan from anywhere (our planners, a file, someone else's code) enters the pipeline here and is
validated the same way. File format: `.npz` with `positions` (N, T, 2) float and `dt` (s); extra arrays
(diagnostics a planner recorded) may ride along under other keys and are ignored by loaders.
"""

from __future__ import annotations

import json
import math
import os
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from simplan import limits
from simplan.errors import UserError
from simplan.geometry import segment_points
from simplan.limits import short


@dataclass(frozen=True, eq=False)
class Plan:
    """N robot paths of T waypoints in world metres, `dt` seconds apart (validated on construction)."""

    positions: np.ndarray  # (N, T, 2) world metres
    dt: float  # seconds between waypoints
    info: dict = field(default_factory=dict)  # JSON-able facts from the planner (lands in report.json)
    arrays: dict = field(default_factory=dict)  # extra numpy arrays saved beside positions in plan.npz

    def __post_init__(self):
        try:  # Plan("abc", 0.5) was numpy's ValueError, a complex array lost its imaginary parts
            p = np.asarray(self.positions)
            if p.dtype.kind not in "fiu":
                raise TypeError
            p = p.astype(float, copy=False)
        except (TypeError, ValueError):
            raise UserError(f"plan positions: expected real numbers (N, T, 2), got {short(self.positions)}") from None
        if p.ndim != 3 or p.shape[2] != 2 or p.shape[1] < 2 or p.shape[0] < 1:
            raise UserError(f"plan positions: expected shape (N, T≥2, 2), got {tuple(p.shape)}")
        if not np.all(np.isfinite(p)):
            raise UserError("plan positions: contain NaN or infinite values")
        dt_ok = isinstance(self.dt, (int, float, np.integer, np.floating)) and not isinstance(self.dt, (bool, np.bool_))
        if not (dt_ok and np.isfinite(self.dt) and self.dt > 0):
            raise UserError(f"plan dt: must be a finite number > 0, got {short(self.dt)}")
        if not isinstance(self.info, dict):  # info=5 was an AttributeError at the first .get()
            raise UserError(f"plan info: expected a dict of the planner's facts, got {type(self.info).__name__}")
        if not isinstance(self.arrays, dict):
            raise UserError(f"plan arrays: expected a dict of numpy arrays, got {type(self.arrays).__name__}")
        for key, value in self.arrays.items():  # an object array was pickled into plan.npz by save_plan
            try:
                numeric = isinstance(key, str) and not np.asarray(value).dtype.hasobject
            except (TypeError, ValueError):  # ragged lists
                numeric = False
            if not numeric:
                raise UserError(f"plan arrays: {short(key)} must name a numpy array without objects (plan files hold no pickles)")
        object.__setattr__(self, "positions", p)
        object.__setattr__(self, "dt", float(self.dt))

    @property
    def n_robots(self) -> int:
        """Number of robots N."""
        return self.positions.shape[0]

    @property
    def horizon(self) -> int:
        """Number of waypoints T."""
        return self.positions.shape[1]

    @property
    def seconds(self) -> float:
        """Plan time of the last waypoint, (T − 1)·dt."""
        return (self.horizon - 1) * self.dt


def json_default(x):
    """numpy scalars and arrays as JSON; anything else a planner put in its info as its string."""
    if isinstance(x, (np.floating, np.integer, np.bool_)):
        return x.item()
    if isinstance(x, np.ndarray):
        return x.tolist()
    return str(x)


def save_plan(plan: Plan, path: str | Path) -> None:
    """Write plan.npz (positions, dt, info as JSON text, and any extra arrays). Never pickles. Through an
    open file: given a name, np.savez appends '.npz' unless it ends so (case-sensitively: `-o p.NPZ` left
    p.NPZ empty and the plan in a stray temporary file)."""
    extra = {f"extra_{k}": np.asarray(v) for k, v in plan.arrays.items()}
    with open(path, "wb") as f:
        np.savez(
            f,
            allow_pickle=False,
            positions=plan.positions,
            dt=np.float64(plan.dt),
            # (default=float: an array in a user's planner's info was a TypeError after the whole run)
            info=np.array(json.dumps(plan.info, default=json_default)),
            **extra,
        )


_INFO_MAX_BYTES = 1024 * 1024  # the planner's JSON facts; more is not facts


def _member_header(zf: zipfile.ZipFile, key: str) -> tuple[tuple, np.dtype]:
    """(shape, dtype) of one .npy member, read from its header alone (nothing allocated yet)."""
    with zf.open(f"{key}.npy") as f:
        version = np.lib.format.read_magic(f)
        read = np.lib.format.read_array_header_1_0 if version == (1, 0) else np.lib.format.read_array_header_2_0
        shape, _, dtype = read(f)
    return tuple(shape), dtype


def _check_header(path: Path, zf: zipfile.ZipFile, keys: set[str]) -> None:
    """Shapes, dtypes and sizes of positions, dt and info, before any of them is loaded."""
    shape, dtype = _member_header(zf, "positions")
    if dtype.kind not in "fiu":
        raise UserError(f"{short(path)}: positions must be real numbers, got dtype {short(str(dtype))}")
    if len(shape) != 3 or shape[2] != 2 or shape[1] < 2 or shape[0] < 1:
        raise UserError(f"{short(path)}: positions: expected shape (N, T≥2, 2), got {short(shape)}")
    _check_size(short(path), shape[0], shape[1])
    shape, dtype = _member_header(zf, "dt")
    if dtype.kind not in "fiu" or math.prod(shape) != 1:
        raise UserError(f"{short(path)}: dt must be a single real number (seconds), got {short(str(dtype))} {short(shape)}")
    if "info" in keys:
        shape, dtype = _member_header(zf, "info")
        if dtype.kind != "U" or shape != () or dtype.itemsize > 4 * _INFO_MAX_BYTES:
            raise UserError(f"{short(path)}: info must be one JSON text of at most 1 MiB")


def _check_size(where: str, n: int, t: int) -> None:
    if n > limits.ROBOTS_MAX or t > limits.WAYPOINTS_MAX or n * t > limits.PLAN_POINTS_MAX:
        raise UserError(
            f"{where}: {n} robots × {t} waypoints; at most {limits.ROBOTS_MAX} robots, "
            f"{limits.WAYPOINTS_MAX} waypoints and {limits.PLAN_POINTS_MAX} in all"
        )


def _check_dt(where: str, dt: float) -> None:
    lo, hi = limits.PLAN_DT_RANGE
    if not (math.isfinite(dt) and lo <= dt <= hi):
        raise UserError(f"{where}: dt must be in [{lo:g}, {hi:g}] s, got {short(dt)}")


def _check_motion(where: str, positions: np.ndarray, coord_max: float) -> None:
    """Waypoints inside the coordinate bound; no robot jumps more than PLAN_STEP_MAX between two."""
    if not np.isfinite(positions).all():
        raise UserError(f"{where}: positions contain NaN or infinite values")
    big = float(np.abs(positions).max())
    if big > coord_max:
        raise UserError(f"{where}: a waypoint lies {big:.3g} m from the origin; at most {coord_max:g} m")
    step = np.linalg.norm(np.diff(positions, axis=1), axis=-1)
    i, k = np.unravel_index(int(np.argmax(step)), step.shape)
    if step[i, k] > limits.PLAN_STEP_MAX:
        raise UserError(
            f"{where}: robot {i} jumps {step[i, k]:.3g} m between waypoints {k} and {k + 1}; "
            f"at most {limits.PLAN_STEP_MAX:g} m"
        )


def _parse_info(where: str, text: str) -> dict:
    try:  # NaN and Infinity (Python's json writes them) are not JSON: null, or report.json carried them
        info = json.loads(text, parse_constant=lambda name: None)
    except (ValueError, RecursionError):
        raise UserError(f"{where}: info is not valid JSON") from None
    if not isinstance(info, dict):
        raise UserError(f"{where}: info must be a JSON object (a mapping), got {type(info).__name__}")
    return _check_info(where, info)


def _check_info(where: str, info: dict) -> dict:
    """The facts simplan reads from a plan's info: `planner` a short name (made printable), `seed` in range."""
    if "planner" in info and not (isinstance(info["planner"], str) and 0 < len(info["planner"]) <= 200):
        raise UserError(f"{where}: info.planner must be a name of at most 200 characters")
    if "planner" in info and not info["planner"].isprintable():  # printed on the terminal and in the
        # report: an ANSI escape or a newline reached both
        info = {**info, "planner": "".join(c if c.isprintable() else "_" for c in info["planner"])}
    seed = info.get("seed")
    if isinstance(seed, np.integer):
        seed = int(seed)
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed <= limits.SEED_MAX):
        raise UserError(f"{where}: info.seed must be a whole number in 0..{limits.SEED_MAX} or absent")
    return info


def check_bounds(plan: Plan, coord_max: float = limits.COORD_MAX, where: str = "plan") -> Plan:
    """A Plan made in code (the Python API, a user's planner object) held to a plan file's bounds: size,
    dt, coordinates, steps and info. `simplan.execute(scenario, Plan(p, dt=1e6))` grew a 24 GB timing
    array; a file with that dt is refused by `load_plan`. Returns the plan (its info's planner printable)."""
    _check_size(where, plan.n_robots, plan.horizon)
    _check_dt(where, plan.dt)
    _check_motion(where, plan.positions, coord_max)
    info = _check_info(where, plan.info)
    if info is plan.info:
        return plan
    return Plan(positions=plan.positions, dt=plan.dt, info=info, arrays=plan.arrays)


def coordinate_bound(scenario) -> float:
    """How far from the origin a plan's waypoints may lie for `scenario`: limits.COORD_MAX, or farther for
    a grid map that itself reaches farther (a 600 × 600 map at 1 m cells), plus one plan step."""
    (x0, y0), (x1, y1) = scenario.bounds(margin=limits.PLAN_STEP_MAX)
    return max(limits.COORD_MAX, abs(x0), abs(y0), abs(x1), abs(y1))


def load_plan(path: str | Path, n_robots: int | None = None, coord_max: float = limits.COORD_MAX) -> Plan:
    """Read and validate a plan file; `n_robots` (from the scenario) must match when given; waypoints
    within `coord_max` of the origin (`coordinate_bound(scenario)` for a scenario's plan).

    Never unpickles; shapes, dtypes and sizes are checked from the array headers before anything is
    loaded, then dt, waypoint bounds, jumps and the info mapping — all before any simulation.
    """
    path = limits.check_path(path, "plan file")
    if not path.is_file():
        raise UserError(f"plan file not found: {short(path)}")
    try:
        with zipfile.ZipFile(path) as zf:
            keys = {n[:-4] for n in zf.namelist() if n.endswith(".npy")}
            missing = {"positions", "dt"} - keys
            if missing:
                raise UserError(f"{short(path)}: plan file lacks '{sorted(missing)[0]}' (needs positions and dt)")
            _check_header(path, zf, keys)
        with np.load(path, allow_pickle=False) as f:
            positions = np.asarray(f["positions"], float)
            dt = float(np.asarray(f["dt"]).reshape(()))
            info_text = str(f["info"]) if "info" in keys else "{}"
    except UserError:
        raise
    except (OSError, ValueError, zipfile.BadZipFile, EOFError, KeyError, NotImplementedError) as e:
        raise UserError(f"{short(path)}: not a readable .npz plan file ({type(e).__name__})") from None
    _check_dt(short(path), dt)
    _check_motion(short(path), positions, coord_max)
    info = _parse_info(short(path), info_text)
    plan = Plan(positions=positions, dt=dt, info=info)
    if n_robots is not None and plan.n_robots != n_robots:
        raise UserError(f"{short(path)}: plan has {plan.n_robots} robots, the scenario has {n_robots}")
    return plan


def safe_output_path(path: str | Path) -> Path:
    """Refuse to overwrite a user's file; its folder must exist and be writable (a real probe)."""
    from simplan.outputs import check_writable

    path = limits.check_path(path, "output")
    if os.path.lexists(path):
        raise UserError(f"{short(path)} exists; refusing to overwrite it (choose another name or delete it)")
    if not path.parent.is_dir():
        raise UserError(f"cannot write {short(path)}: folder {short(path.parent)} does not exist")
    check_writable(path, "output")
    return path


# ---------------------------------------------------------------- metrics


def path_lengths(positions: np.ndarray) -> np.ndarray:
    """Length in metres of each robot's polyline, (N,)."""
    return np.linalg.norm(np.diff(positions, axis=1), axis=-1).sum(axis=1)


def closest_approach(d0: np.ndarray, d1: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Offsets d0 → d1 (..., 2) moving linearly over s ∈ [0, 1]: smallest norm and the s where it falls."""
    e = d1 - d0
    ee = (e * e).sum(-1)
    s = np.clip(-(d0 * e).sum(-1) / np.where(ee > 0, ee, 1.0), 0.0, 1.0)
    return np.linalg.norm(d0 + s[..., None] * e, axis=-1), s


def segment_distances(a0, a1, b0, b1) -> np.ndarray:
    """Smallest distance between points moving linearly a0 → a1 and b0 → b1 over the same interval
    (closed form; broadcasts over leading axes of (..., 2) arrays)."""
    a0, a1 = np.asarray(a0, float), np.asarray(a1, float)
    return closest_approach(a0 - b0, a1 - b1)[0]


def min_pairwise_distance(positions: np.ndarray) -> tuple[float, tuple[int, int], float]:
    """Smallest centre distance between any two robots over time, between waypoints too.

    Between waypoints t and t+1 both robots move linearly, so their offset d(s) = d0 + s·(d1 − d0) is
    linear in s ∈ [0, 1] and its minimum norm has a closed form. Returns (distance, (i, j), t + s).
    """
    n = positions.shape[0]
    if n < 2:
        return float("inf"), (-1, -1), 0.0
    best = (float("inf"), (-1, -1), 0.0)
    for a in range(n - 1):  # one robot against the later ones: memory O(N·T), not O(N²·T)
        d = positions[a] - positions[a + 1 :]  # (n-a-1, T, 2)
        closest, s = closest_approach(d[:, :-1], d[:, 1:])  # (n-a-1, T-1)
        p, t = np.unravel_index(np.argmin(closest), closest.shape)
        if closest[p, t] < best[0]:
            best = (float(closest[p, t]), (a, a + 1 + int(p)), float(t + s[p, t]))
    return best


_CLEARANCE_NEAR_M = 2.0  # min_obstacle_clearance asks the SDF below this first (on big maps: the tiles)


def min_obstacle_clearance(positions: np.ndarray, obstacle_field) -> float:
    """Smallest SDF of any robot centre along its path (sampled every 2 cm); inf with no obstacles.

    This is centre-to-surface distance: the disc touches an obstacle when it falls below robot_radius.
    """
    if len(obstacle_field) == 0:
        return float("inf")
    points = np.concatenate([segment_points(p) for p in positions])
    # below NEAR_M the tiled SDF's minimum is the very float (every value is ≥ the true one, the
    # nearest point's is the true one); only a path that never comes that near is measured whole
    low = float(obstacle_field.sdf(points, below=_CLEARANCE_NEAR_M).min())
    return low if low < _CLEARANCE_NEAR_M else float(obstacle_field.sdf(points).min())


def plan_metrics(plan: Plan, scenario) -> dict:
    """The `plan` section of report.json."""
    lengths = path_lengths(plan.positions)
    dmin, pair, when = min_pairwise_distance(plan.positions)
    goal_err = np.linalg.norm(plan.positions[:, -1] - scenario.goals, axis=-1)
    start_err = np.linalg.norm(plan.positions[:, 0] - scenario.starts, axis=-1)
    return {
        "seconds": plan.seconds,
        "waypoints": plan.horizon,
        "dt": plan.dt,
        "length_m": {"min": float(lengths.min()), "mean": float(lengths.mean()), "max": float(lengths.max())},
        "min_robot_distance_m": _finite_or_none(dmin),
        "min_robot_distance_pair": list(pair) if np.isfinite(dmin) else None,
        "min_robot_distance_time_s": when * plan.dt if np.isfinite(dmin) else None,
        "min_obstacle_clearance_m": _finite_or_none(
            min_obstacle_clearance(plan.positions, scenario.obstacle_field)
        ),
        "goal_error_m": {"max": float(goal_err.max()), "per_robot": goal_err.tolist()},
        "start_error_m": {"max": float(start_err.max())},
    }


def _finite_or_none(x: float):
    return float(x) if np.isfinite(x) else None
