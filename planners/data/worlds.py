"""Random rectangular worlds of circles and rotated boxes — the maps the training trajectories live in.

A world is a pure function of (WorldConfig, seed), so a trajectory's world can be rebuilt from the seed
saved beside it. The obstacles are the same primitives (and the same exact SDF) as scenarios use.
Worlds come in three kinds so the data covers both the free-space swaps (straight lines the model must
know well) and cluttered detours: empty, sparse (a few obstacles) and cluttered (a target occupancy).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from simplan.errors import UserError
from simplan.geometry import Box, Circle, ObstacleField, SdfGrid, grid_axes


@dataclass(frozen=True)
class WorldConfig:
    size: float = 18.0  # side of the square world (m): fits the 16.5 m start–goal distances
    resolution: float = 0.05  # m per cell (the paper's environment resolution)
    pad: float = 0.5  # grid margin around the world (m), so paths may skirt obstacles on the border
    empty_fraction: float = 0.12  # share of worlds without obstacles
    sparse_fraction: float = 0.18  # share of worlds with 1..sparse_max obstacles
    sparse_max: int = 4
    occupancy: tuple[float, float] = (0.04, 0.22)  # cluttered worlds: obstacle area / world area
    circle_radius: tuple[float, float] = (0.25, 1.2)
    box_side: tuple[float, float] = (0.3, 2.5)
    max_obstacles: int = 300
    sdf_cap: float = 1.0  # raster is exact below this distance (m), clipped above: all the planner needs

    def validate(self) -> None:
        if not (self.size > 0 and self.resolution > 0 and self.pad >= 0):
            raise UserError("world: size and resolution must be > 0 and pad ≥ 0")
        if (self.size + 2 * self.pad) / self.resolution > 2000:
            raise UserError(f"world: {self.size} m at {self.resolution} m/cell is over 2000 cells a side")
        lo, hi = self.occupancy
        if not 0 <= lo <= hi <= 0.9:
            raise UserError(f"world: occupancy must satisfy 0 ≤ min ≤ max ≤ 0.9, got {lo}, {hi}")
        if not (
            0 <= self.empty_fraction
            and 0 <= self.sparse_fraction
            and self.empty_fraction + self.sparse_fraction <= 1
        ):
            raise UserError("world: empty_fraction and sparse_fraction must be ≥ 0 and sum to ≤ 1")
        for name in ("circle_radius", "box_side"):
            a, b = getattr(self, name)
            if not 0 < a <= b:
                raise UserError(f"world: {name} must satisfy 0 < min ≤ max, got {a}, {b}")


@dataclass(frozen=True, eq=False)
class World:
    seed: int
    size: float
    field: ObstacleField
    grid: SdfGrid  # truncated SDF raster covering [-pad, size + pad]²

    def contains(self, points: np.ndarray, margin: float = 0.0) -> np.ndarray:
        p = np.asarray(points)
        return np.all((p >= margin) & (p <= self.size - margin), axis=-1)


def _obstacle(cfg: WorldConfig, rng: np.random.Generator):
    center = tuple(float(v) for v in rng.uniform(0.0, cfg.size, 2))
    if rng.random() < 0.5:
        r = float(rng.uniform(*cfg.circle_radius))
        return Circle(center, r), math.pi * r * r
    w, h = (float(v) for v in rng.uniform(*cfg.box_side, 2))
    return Box(center, (w, h), float(rng.uniform(0.0, math.pi))), w * h


def make_world(cfg: WorldConfig, seed: int) -> World:
    rng = np.random.default_rng(seed)
    u = rng.random()
    obstacles = []
    if u < cfg.empty_fraction:
        pass
    elif u < cfg.empty_fraction + cfg.sparse_fraction:
        obstacles = [_obstacle(cfg, rng)[0] for _ in range(int(rng.integers(1, cfg.sparse_max + 1)))]
    else:
        target = rng.uniform(*cfg.occupancy) * cfg.size**2
        area = 0.0
        while area < target and len(obstacles) < cfg.max_obstacles:
            o, a = _obstacle(cfg, rng)
            obstacles.append(o)
            area += a  # overlaps make the real occupancy a little lower: fine, it is a knob
    field = ObstacleField(obstacles)
    lower, upper = (-cfg.pad, -cfg.pad), (cfg.size + cfg.pad, cfg.size + cfg.pad)
    grid = truncated_sdf_grid(field, lower, upper, cfg.resolution, cfg.sdf_cap)
    return World(seed=int(seed), size=cfg.size, field=field, grid=grid)


def _extent(o) -> float:
    return o.radius if isinstance(o, Circle) else 0.5 * math.hypot(*o.size)


def truncated_sdf_grid(field: ObstacleField, lower, upper, resolution: float, cap: float) -> SdfGrid:
    """Same cells as `geometry.rasterize`, but each obstacle is evaluated only in a window of `cap` metres
    around it: values below `cap` are exact, the rest read `cap`. This is ~20x cheaper than the full
    raster for cluttered worlds (obstacles × cells) and is all that occupancy and clearance need."""
    xs, ys = grid_axes(lower, upper, resolution)
    values = np.full((len(ys), len(xs)), cap)
    for o in field.obstacles:
        reach = _extent(o) + cap
        cx, cy = o.center
        j0, j1 = np.searchsorted(xs, [cx - reach, cx + reach])
        i0, i1 = np.searchsorted(ys, [cy - reach, cy + reach])
        if j0 >= j1 or i0 >= i1:
            continue
        gx, gy = np.meshgrid(xs[j0:j1], ys[i0:i1])
        d = ObstacleField([o]).sdf(np.stack([gx, gy], axis=-1))
        np.minimum(values[i0:i1, j0:j1], d, out=values[i0:i1, j0:j1])
    return SdfGrid(values=values, origin=(float(xs[0]), float(ys[0])), resolution=resolution)
