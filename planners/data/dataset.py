"""The training-set pipeline: random world → start/goal → grid shortest path → trajopt → T=60 trajectory.

Work is cut into chunks; `generate_chunk(config, index)` is a pure function of its arguments (seeded with
SeedSequence([seed, index])), so the output is byte-identical whatever the worker count or executor.
Chunks run on a simplan.executors executor (a local process pool, or Ray tasks across machines); the
driver writes each finished chunk to `<out>.chunks/` (atomically) and keeps it there until the end, so an
interrupted run resumes where it stopped, with either executor.

File (`.npz`, no pickles; FORMAT_VERSION): `trajectories` float32 (M, T, 2) in the paper's frame
(start at the origin, divided by `scale` = 10 m) — the only array training reads — and per trajectory
`world_seed` int64 (rebuild the world with `make_world(config.world, seed)`), `start`, `goal` (M, 2)
world metres, `length` (M,) metres, `astar_waypoints` (M,), `clearance` (M,) exact min SDF (m, inf in
an empty world); plus `config` (JSON of DatasetConfig) and `format_version`.
Held-out split: the same command with another `--seed` (chunk seeds then differ from the training
set's, so worlds and start/goal pairs are drawn independently).
"""

from __future__ import annotations

import json
import os
import shutil
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import numpy as np

from planners.data.astar import GridGraph, inflated_free
from planners.data.trajopt import TrajoptConfig, arc_length, clearance, optimize, resample
from planners.data.worlds import WorldConfig, make_world
from simplan.errors import UserError
from simplan.limits import check_path, short
from simplan.outputs import check_writable

FORMAT_VERSION = 1
REJECT_KINDS = ("no_start", "unreachable", "short", "collision")


@dataclass(frozen=True)
class DatasetConfig:
    n: int = 20000
    seed: int = 0
    chunk_size: int = 100
    horizon: int = 60  # T
    min_waypoints: int = 60  # keep paths with at least this many A* cells (the paper's rule)
    scale: float = 10.0  # metres per unit of the normalised frame
    robot_radius: float = 0.3
    inflate_margin: float = 0.1  # A* cells need SDF > radius + this
    endpoint_margin: float = 0.2  # starts and goals need SDF ≥ radius + this
    verify_margin: float = 0.05  # the final trajectory needs SDF ≥ radius + this, densely
    min_distance: float = 3.0  # straight start–goal distance range (m); swap-32 spans 12.7 m
    max_distance: float = 16.5
    starts_per_world: int = 4  # one world (raster, graph) serves several starts ...
    goals_per_start: int = 2  # ... and one search from a start serves several goals
    sample_tries: int = 50  # bounded rejection sampling for each start and goal
    max_failed_worlds: int = 30  # this many worlds in a row without a kept trajectory: give up
    world: WorldConfig = field(default_factory=WorldConfig)
    trajopt: TrajoptConfig = field(default_factory=TrajoptConfig)

    def to_json(self) -> str:
        return json.dumps(asdict(self), sort_keys=True)

    @classmethod
    def from_json(cls, text: str) -> DatasetConfig:
        d = json.loads(text)
        w = d.pop("world")
        w = WorldConfig(**{k: tuple(v) if isinstance(v, list) else v for k, v in w.items()})
        return cls(world=w, trajopt=TrajoptConfig(**d.pop("trajopt")), **d)

    def validate(self) -> None:
        if self.n <= 0:
            raise UserError(f"--n must be > 0, got {self.n}")
        if self.chunk_size <= 0 or self.horizon < 2 or self.scale <= 0:
            raise UserError("--chunk-size must be > 0, horizon ≥ 2 and scale > 0")
        if not 0 < self.min_distance <= self.max_distance:
            raise UserError(
                f"--min-distance/--max-distance: need 0 < min ≤ max, got {self.min_distance}, "
                f"{self.max_distance}"
            )
        shortest = (self.min_waypoints - 1) * self.world.resolution  # a straight run of that many cells
        if self.max_distance < shortest:
            raise UserError(
                f"--max-distance {self.max_distance} m: paths that short never have {self.min_waypoints} "
                f"grid waypoints (needs ≥ {shortest:.2f} m)"
            )
        if self.max_distance > self.world.size * 2**0.5:
            raise UserError(f"--max-distance {self.max_distance} m does not fit a {self.world.size} m world")
        if self.robot_radius <= 0 or min(self.inflate_margin, self.endpoint_margin, self.verify_margin) < 0:
            raise UserError("robot_radius must be > 0 and the margins ≥ 0")
        self.world.validate()

    @property
    def n_chunks(self) -> int:
        return -(-self.n // self.chunk_size)


# ---------------------------------------------------------------- one chunk (pure)


def _draw_pair(world, cfg: DatasetConfig, rng: np.random.Generator):
    """Start and first goal: distance and heading first, then a start where the segment fits the world,
    so long distances are as common as short ones (rejection from a fixed start would favour short)."""
    need = cfg.robot_radius + cfg.endpoint_margin
    size = world.size
    for _ in range(cfg.sample_tries):
        d = rng.uniform(cfg.min_distance, cfg.max_distance)
        a = rng.uniform(0.0, 2 * np.pi)
        v = d * np.array([np.cos(a), np.sin(a)])
        lo, hi = np.maximum(0.0, -v), np.minimum(size, size - v)
        if np.any(lo >= hi):
            continue
        s = rng.uniform(lo, hi)
        pts = np.stack([s, s + v])
        if np.all(world.field.sdf(pts) >= need):
            return pts[0], pts[1]
    return None


def _draw_goal(world, cfg: DatasetConfig, rng, start, dist):
    need = cfg.robot_radius + cfg.endpoint_margin
    for _ in range(cfg.sample_tries):
        d = rng.uniform(cfg.min_distance, cfg.max_distance)
        a = rng.uniform(0.0, 2 * np.pi)
        g = start + d * np.array([np.cos(a), np.sin(a)])
        if (
            world.contains(g)
            and world.field.sdf(g) >= need
            and np.isfinite(dist[tuple(world.grid.world_to_cell(g))])
        ):
            return g
    return None


def _trajectory(world, cfg: DatasetConfig, path: np.ndarray):
    """Optimised, evenly resampled T-point trajectory that passes the dense exact check, else the
    resampled grid path if that passes, else None."""
    need = cfg.robot_radius + cfg.verify_margin
    traj = resample(optimize(path, world.grid, cfg.robot_radius, cfg.trajopt, cfg.horizon), cfg.horizon)
    c = clearance(traj, world.field)
    if c >= need:
        return traj, c
    traj = resample(path, cfg.horizon)
    c = clearance(traj, world.field)
    return (traj, c) if c >= need else None


def generate_chunk(cfg: DatasetConfig, index: int) -> dict[str, np.ndarray]:
    """Trajectories number index·chunk_size … of the set, with their metadata and reject counts."""
    rng = np.random.default_rng(np.random.SeedSequence([cfg.seed, index]))
    count = min(cfg.chunk_size, cfg.n - index * cfg.chunk_size)
    out = {
        k: []
        for k in ("trajectories", "world_seed", "start", "goal", "length", "astar_waypoints", "clearance")
    }
    rejects = dict.fromkeys(REJECT_KINDS, 0)
    failed_worlds = 0
    while len(out["length"]) < count:
        world_seed = int(rng.integers(0, 2**63 - 1))
        world = make_world(cfg.world, world_seed)
        graph = GridGraph(inflated_free(world.grid.values, cfg.robot_radius + cfg.inflate_margin))
        kept_before = len(out["length"])
        for _ in range(cfg.starts_per_world):
            pair = _draw_pair(world, cfg, rng)
            if pair is None:
                rejects["no_start"] += 1
                continue
            start, goal = pair
            dist, pred = graph.search(tuple(world.grid.world_to_cell(start)))
            for k in range(cfg.goals_per_start):
                if k > 0:
                    goal = _draw_goal(world, cfg, rng, start, dist)
                    if goal is None:
                        rejects["no_start"] += 1
                        continue
                cells = graph.path(dist, pred, tuple(world.grid.world_to_cell(goal)))
                if cells is None:
                    rejects["unreachable"] += 1
                    continue
                if len(cells) < cfg.min_waypoints:
                    rejects["short"] += 1
                    continue
                path = world.grid.cell_to_world(cells)
                path[0], path[-1] = start, goal  # exact endpoints (≤ half a cell from the cell centres)
                result = _trajectory(world, cfg, path)
                if result is None:
                    rejects["collision"] += 1
                    continue
                traj, clear = result
                out["trajectories"].append(((traj - start) / cfg.scale).astype(np.float32))
                out["world_seed"].append(world_seed)
                out["start"].append(start)
                out["goal"].append(goal)
                out["length"].append(arc_length(traj))
                out["astar_waypoints"].append(len(cells))
                out["clearance"].append(clear)
                if len(out["length"]) == count:
                    break
            if len(out["length"]) == count:
                break
        failed_worlds = failed_worlds + 1 if len(out["length"]) == kept_before else 0
        if failed_worlds >= cfg.max_failed_worlds:
            detail = ", ".join(f"{k} {v}" for k, v in rejects.items())
            raise UserError(
                f"no trajectory could be kept in {failed_worlds} worlds in a row ({detail}): "
                "lower --occupancy or adjust the distance range"
            )
    arrays = {
        "trajectories": np.stack(out["trajectories"]).astype(np.float32),
        "world_seed": np.array(out["world_seed"], np.int64),
        "start": np.array(out["start"], np.float64).reshape(-1, 2),
        "goal": np.array(out["goal"], np.float64).reshape(-1, 2),
        "length": np.array(out["length"], np.float64),
        "astar_waypoints": np.array(out["astar_waypoints"], np.int32),
        "clearance": np.array(out["clearance"], np.float64),
    }
    arrays["rejects"] = np.array([rejects[k] for k in REJECT_KINDS], np.int64)
    return arrays


# ---------------------------------------------------------------- running, resuming, saving


def _chunk_path(folder: Path, index: int) -> Path:
    return folder / f"chunk_{index:05d}.npz"


def _write_npz(path: Path, arrays: dict) -> None:
    """Atomic: written beside the target and renamed, so a killed run never leaves half a file (the
    temporary name does not end in .npz, so it is never taken for a chunk)."""
    tmp = path.with_name(path.name + ".part")
    with tmp.open("wb") as f:
        np.savez(f, **arrays)
    os.replace(tmp, path)


def write_chunk(folder: Path, index: int, arrays: dict) -> None:
    _write_npz(_chunk_path(Path(folder), index), arrays)


def check_output(out: Path) -> Path:
    """Refuse an existing output (no silent overwrite) or a folder we cannot create or write."""
    out = check_path(out, "--out")
    if os.path.lexists(out):
        raise UserError(f"{short(out)} exists; refusing to overwrite it (choose another --out or delete it)")
    if out.suffix != ".npz":
        raise UserError(f"--out must end in .npz, got {out}")
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise UserError(f"cannot create folder {out.parent}: {e.strerror}") from None
    check_writable(out, "--out")  # a real probe: root, read-only mounts and /proc pass os.access
    return out


def _prepare_chunks(cfg: DatasetConfig, out: Path) -> Path:
    folder = out.with_name(out.name + ".chunks")
    stamp = folder / "config.json"
    if folder.exists() and any(folder.glob("chunk_*.npz")):
        if not stamp.is_file() or stamp.read_text() != cfg.to_json():
            raise UserError(
                f"{folder} holds chunks of another configuration; delete it or rerun with the "
                "same settings to resume"
            )
    else:  # new, or left by a run that stopped before its first chunk: nothing to keep
        folder.mkdir(exist_ok=True)
        stamp.write_text(cfg.to_json())
    return folder


def build_dataset(
    cfg: DatasetConfig, out: str | Path, workers: int = 2, progress: bool = True, executor=None
) -> dict:
    """Generate (or resume) the set on `executor` (default: a local pool of `workers` processes) and
    write it to `out`; returns a summary (counts, rejects, seconds)."""
    import contextlib
    import time

    from simplan.executors import ClusterBar, LocalExecutor, Lost

    cfg.validate()
    if workers < 1:
        raise UserError(f"--workers must be ≥ 1, got {workers}")
    out = check_output(Path(out))
    folder = _prepare_chunks(cfg, out)
    todo = [i for i in range(cfg.n_chunks) if not _chunk_path(folder, i).is_file()]
    done = cfg.n - sum(min(cfg.chunk_size, cfg.n - i * cfg.chunk_size) for i in todo)
    t0 = time.perf_counter()
    bar = ClusterBar(cfg.n, "dataset", "traj", disable=not progress, initial=done)
    rejects, lost = 0, []
    try:
        with contextlib.ExitStack() as stack:
            if executor is None:
                executor = stack.enter_context(LocalExecutor(min(workers, max(1, len(todo)))))
            for k, arrays in executor.map_unordered(generate_chunk, [(cfg, i) for i in todo], bar=bar):
                if isinstance(arrays, Lost):
                    lost.append((todo[k], arrays.reason))
                    bar.add(0, failed=True)
                    continue
                write_chunk(folder, todo[k], arrays)
                rejects += int(arrays["rejects"].sum())
                bar.add(len(arrays["length"]), rejects=rejects)
    finally:
        bar.close()
    if lost:
        index, reason = lost[0]
        raise UserError(
            f"{len(lost)} chunk(s) lost (chunk {index}: {reason}); the {cfg.n_chunks - len(lost)} finished "
            f"ones are kept in {folder}: rerun the same command to finish"
        )
    seconds = time.perf_counter() - t0
    parts = [dict(np.load(_chunk_path(folder, i), allow_pickle=False)) for i in range(cfg.n_chunks)]
    arrays = {k: np.concatenate([p[k] for p in parts]) for k in parts[0] if k != "rejects"}
    reject_counts = np.sum([p["rejects"] for p in parts], axis=0)
    arrays["config"] = np.array(cfg.to_json())
    arrays["format_version"] = np.int64(FORMAT_VERSION)
    check_output(out)
    _write_npz(out, arrays)
    shutil.rmtree(folder)
    return {
        "out": str(out),
        "trajectories": int(len(arrays["length"])),
        "generated_now": int(cfg.n - done),
        "seconds": seconds,
        "per_second": (cfg.n - done) / seconds if seconds > 0 else float("nan"),
        "rejects": {k: int(v) for k, v in zip(REJECT_KINDS, reject_counts)},
        "length_m": {
            q: float(np.quantile(arrays["length"], p))
            for q, p in (("min", 0), ("p10", 0.1), ("median", 0.5), ("p90", 0.9), ("max", 1))
        },
    }


def load_dataset(path: str | Path) -> tuple[dict[str, np.ndarray], DatasetConfig]:
    """Arrays and generation config of a dataset file (validated format)."""
    path = check_path(path, "dataset file")
    if not path.is_file():
        raise UserError(f"dataset file not found: {short(path)}")
    try:
        with np.load(path, allow_pickle=False) as f:
            arrays = {k: f[k] for k in f.files}
    except (OSError, ValueError) as e:
        raise UserError(f"{path}: not a readable .npz dataset ({type(e).__name__})") from None
    if "trajectories" not in arrays or "config" not in arrays:
        raise UserError(f"{path}: not a simplan dataset (needs 'trajectories' and 'config')")
    version = int(arrays.get("format_version", -1))
    if version != FORMAT_VERSION:
        raise UserError(f"{path}: dataset format_version {version}, this simplan reads {FORMAT_VERSION}")
    return arrays, DatasetConfig.from_json(str(arrays["config"]))


def with_overrides(cfg: DatasetConfig, **world_fields) -> DatasetConfig:
    """The config with some WorldConfig fields replaced (None means keep)."""
    fields = {k: v for k, v in world_fields.items() if v is not None}
    return replace(cfg, world=replace(cfg.world, **fields)) if fields else cfg
