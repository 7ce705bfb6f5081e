"""Exact signed distance of the obstacle primitives (circles, rotated boxes), in numpy and torch.

One obstacle description feeds the planner's SDF (numpy for metrics and data generation, torch for
differentiable guidance) and the MuJoCo geoms, so planner and physics see one world. Distances are in
metres, negative inside an obstacle; with no obstacles the SDF is +inf.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from simplan import limits, obstacle_tiles
from simplan.errors import UserError


@dataclass(frozen=True)
class Circle:
    """A circular obstacle (metres)."""

    center: tuple[float, float]
    radius: float

    def to_dict(self) -> dict:
        """The YAML obstacle mapping."""
        return {"type": "circle", "center": list(self.center), "radius": self.radius}


@dataclass(frozen=True)
class Box:
    """A rectangular obstacle, rotated by `yaw` about its centre (metres, radians)."""

    center: tuple[float, float]
    size: tuple[float, float]  # full side lengths
    yaw: float = 0.0  # radians, counter-clockwise

    def to_dict(self) -> dict:
        """The YAML obstacle mapping."""
        return {"type": "box", "center": list(self.center), "size": list(self.size), "yaw": self.yaw}


Obstacle = Circle | Box


_SDF_PAIRS_PER_CHUNK = 1_000_000  # point-obstacle pairs per vectorised SDF evaluation (~100 MB of temporaries)
_TILED_POINTS_PER_CHUNK = 65_536  # points per tiled evaluation (times their tiles' list lengths)


class ObstacleField:
    """Obstacles packed into arrays so the SDF of many points is one vectorised expression."""

    def __init__(self, obstacles: tuple[Obstacle, ...] | list[Obstacle]):
        self.obstacles = tuple(obstacles)
        circles = [o for o in self.obstacles if isinstance(o, Circle)]
        boxes = [o for o in self.obstacles if isinstance(o, Box)]
        self.circle_centers = np.array([c.center for c in circles], float).reshape(-1, 2)
        self.circle_radii = np.array([c.radius for c in circles], float)
        self.box_centers = np.array([b.center for b in boxes], float).reshape(-1, 2)
        self.box_half = np.array([b.size for b in boxes], float).reshape(-1, 2) / 2.0
        yaw = np.array([b.yaw for b in boxes], float)
        self.box_cos, self.box_sin = np.cos(yaw), np.sin(yaw)
        self._cache: dict = {}

    def __len__(self) -> int:
        return len(self.obstacles)

    def sdf(self, points: np.ndarray, below: float | None = None) -> np.ndarray:
        """Signed distance (..., ) of points (..., 2); +inf when there are no obstacles. Evaluated in
        chunks of points so that points × obstacles stays bounded (a 100 s execution among 2,500 grid-map
        boxes asked for 12 GB at once); each value is the same elementwise expression either way.
        below: only values below this are wanted: there the very floats, elsewhere a value ≥ it (a
        field of many obstacles then measures each point against its tile's: obstacle_tiles.py)."""
        p = np.asarray(points, float)
        flat = p.reshape(-1, 2)
        tiles = self._tiles(below) if len(flat) else None
        if tiles is not None:
            return self._sdf_tiled(flat, tiles).reshape(p.shape[:-1])
        step = max(1, _SDF_PAIRS_PER_CHUNK // max(1, len(self)))
        if len(flat) <= step:
            return self._sdf(p)
        out = np.empty(len(flat))
        for k in range(0, len(flat), step):
            out[k : k + step] = self._sdf(flat[k : k + step])
        return out.reshape(p.shape[:-1])

    def _sdf(self, p: np.ndarray) -> np.ndarray:
        return _sdf_of(p[..., None, :], *self._arrays())

    def _arrays(self) -> tuple:
        """(circles, boxes): (centres, radii) and (centres, half sizes, cos, sin) of the yaw, or None
        for a kind the field has none of (the expressions below take these, or their tile lists')."""
        circles = (self.circle_centers, self.circle_radii) if len(self.circle_radii) else None
        boxes = (self.box_centers, self.box_half, self.box_cos, self.box_sin) if len(self.box_half) else None
        return circles, boxes

    def _sdf_tiled(self, flat: np.ndarray, tiles) -> np.ndarray:
        """sdf(flat, below) of points (P, 2) against their tiles' obstacles (tiles: _tiles(below))."""
        tile = tiles.tile_index(flat)
        out = np.empty(len(flat))
        for k in range(0, len(flat), _TILED_POINTS_PER_CHUNK):
            sl = slice(k, k + _TILED_POINTS_PER_CHUNK)
            out[sl] = _sdf_of(flat[sl, None, :], *self._gathered(tiles, tile[sl]))
        return out

    def _padded(self) -> tuple:
        """_arrays() with a far sentinel appended to each (what a tile list's padding points at)."""
        if "padded" not in self._cache:
            far = obstacle_tiles.SENTINEL_M
            fills = ((far, 0.0), (far, 0.0, 1.0, 0.0))  # (far away, no size, no yaw)
            self._cache["padded"] = tuple(
                None if arrays is None else tuple(np.concatenate([a, np.full((1,) + a.shape[1:], f)]) for a, f in zip(arrays, fill))
                for arrays, fill in zip(self._arrays(), fills)
            )  # fmt: skip
        return self._cache["padded"]

    def _gathered(self, tiles, tile: np.ndarray) -> tuple:
        """_arrays() of each point's tile list: (P, K, ...) arrays (tile: each point's tile index)."""
        circles, boxes = self._padded()
        return (None if circles is None else tuple(a[tiles.circles[tile]] for a in circles),
                None if boxes is None else tuple(a[tiles.boxes[tile]] for a in boxes))  # fmt: skip

    def distances_each(self, points: np.ndarray) -> np.ndarray:
        """Signed distance of point m to obstacle m: points (..., M, 2), one per obstacle (circles first,
        then boxes) → (..., M). The swept plan check evaluates each obstacle at its own point along a
        segment; asking every point about every obstacle would cost M² there."""
        p = np.asarray(points, float)
        which = np.broadcast_to(np.arange(len(self)), p.shape[:-1]).reshape(-1)
        return self.distances_to(p.reshape(-1, 2), which).reshape(p.shape[:-1])

    def distances_to(self, points: np.ndarray, which: np.ndarray) -> np.ndarray:
        """Signed distance of point k to obstacle which[k] (indices as in distances_each: circles
        first, then boxes): points (K, 2) → (K,), each the float distances_each gives that pair."""
        p = np.asarray(points, float)
        which = np.asarray(which, np.int64)
        nc = len(self.circle_radii)
        out = np.empty(len(p))
        c = which < nc
        if c.any():
            q = p[c] - self.circle_centers[which[c]]
            out[c] = np.hypot(q[:, 0], q[:, 1]) - self.circle_radii[which[c]]
        if (~c).any():
            k = which[~c] - nc
            out[~c] = _box_signed(p[~c] - self.box_centers[k], self.box_half[k], self.box_cos[k], self.box_sin[k])
        return out

    def bounding_boxes(self) -> tuple[np.ndarray, np.ndarray]:
        """(lower, upper) corners (M, 2) of each obstacle's axis-aligned bounding box, circles first."""
        ext = np.stack([np.abs(self.box_cos) * self.box_half[:, 0] + np.abs(self.box_sin) * self.box_half[:, 1],
                        np.abs(self.box_sin) * self.box_half[:, 0] + np.abs(self.box_cos) * self.box_half[:, 1]],
                       axis=-1).reshape(-1, 2)  # fmt: skip
        r = self.circle_radii[:, None]
        lo = np.concatenate([self.circle_centers - r, self.box_centers - ext])
        hi = np.concatenate([self.circle_centers + r, self.box_centers + ext])
        return lo, hi

    def distances_and_normals(self, points) -> tuple[np.ndarray, np.ndarray]:
        """Per-obstacle signed distance (N, M) of points (N, 2) and its unit gradient (N, M, 2), circles
        first, then boxes; the min over M is `sdf`. Inside a box the gradient is the nearest face's normal.
        The safety filter's obstacle barriers need every obstacle's distance and normal, not just the min."""
        return _distances_normals_of(np.asarray(points, float)[:, None, :], *self._arrays())

    def nearest(self, points, below: float | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(signed distance (N,), its unit gradient (N, 2)) of the nearest obstacle of each point (N, 2):
        distances_and_normals at the first obstacle of least distance. below: only where the distance
        is below this matters (a clearance hinge): there the very floats, elsewhere a distance ≥ it; a
        field of many obstacles then measures each point against its tile's only (obstacle_tiles.py)."""
        pos = np.asarray(points, float)
        tiles = self._tiles(below) if len(pos) else None
        # (a tile's lists keep the full order, circles first, then boxes, each ascending: the same first)
        arrays = self._arrays() if tiles is None else self._gathered(tiles, tiles.tile_index(pos))
        d, normals = _distances_normals_of(pos[:, None, :], *arrays)
        k = d.argmin(1)
        rows = np.arange(len(d))
        return d[rows, k], normals[rows, k]

    def _tensors(self, device, dtype, padded: bool = False):
        """_arrays() (or _padded()) as torch tensors, made once per device and dtype."""
        key = (str(device), dtype, padded)
        if key not in self._cache:
            import torch

            arrays = self._padded() if padded else self._arrays()
            self._cache[key] = tuple(
                None if kind is None else tuple(torch.as_tensor(a, device=device, dtype=dtype) for a in kind)
                for kind in arrays
            )
        return self._cache[key]

    def sdf_torch(self, points, below: float | None = None):
        """Differentiable signed distance of a torch tensor of points (..., 2), batched over all points.

        Same formula as `sdf`; the norm of the outside part is smoothed by 1e-12 m² so its gradient is
        finite exactly on a box edge (the value changes by at most 1e-6 m).
        below: only where the SDF is below this matters (the clearance hinges): there the very floats
        (and gradients) of the full SDF, elsewhere some value ≥ it; a field of many obstacles then
        measures each point against the obstacles of its tile only (obstacle_tiles.py).
        """
        tiles = self._tiles(below) if points.numel() else None
        if tiles is not None:
            return self._sdf_torch_tiled(points, tiles)
        return _sdf_torch_of(points[..., None, :], *self._tensors(points.device, points.dtype))

    def _tiles(self, below: float | None):
        """The tile lists for this cap (obstacle_tiles.py), made once; None where the field is
        measured whole (no cap, few obstacles, or big obstacles over too many tiles)."""
        if below is None or len(self) < obstacle_tiles.TILES_FROM:
            return None
        key = ("tiles", float(below))
        if key not in self._cache:
            tiles = obstacle_tiles.ObstacleTiles(self, float(below))
            self._cache[key] = tiles if tiles.boxes is not None else None
        return self._cache[key]

    def _sdf_torch_tiled(self, points, tiles: obstacle_tiles.ObstacleTiles):
        """sdf_torch(points, below) of a field of many obstacles: each point against its tile's (tiles:
        _tiles(below))."""
        import torch

        flat = points.reshape(-1, 2)
        # (the tile of a point in float64 whatever its dtype: far from the origin float32 rounding alone
        # could reach the tiles' margin)
        tile = torch.as_tensor(tiles.tile_index(flat.detach().to(torch.float64).cpu().numpy()), device=points.device)
        circles, boxes = self._tensors(points.device, points.dtype, padded=True)
        lists = (tiles.circles, tiles.boxes)
        gathered = []
        for kind, rows in zip((circles, boxes), lists):
            if kind is None:
                gathered.append(None)
                continue
            idx = torch.as_tensor(rows, device=points.device)[tile]  # (P, K): each point's tile's list
            gathered.append(tuple(a[idx] for a in kind))
        return _sdf_torch_of(flat[:, None, :], *gathered).reshape(points.shape[:-1])


def _sdf_of(p: np.ndarray, circles, boxes) -> np.ndarray:
    """Signed distance of points p (..., 1, 2) to the nearest of the given obstacles (_arrays()'
    layout, whole or a tile list's (..., K) gathers); +inf with none."""
    out = np.full(p.shape[:-2], np.inf)
    if circles is not None:
        out = np.minimum(out, _circle_signed(p, *circles).min(axis=-1))
    if boxes is not None:
        centers, half, cos, sin = boxes
        out = np.minimum(out, _box_signed(p - centers, half, cos, sin).min(axis=-1))
    return out


def _distances_normals_of(pos: np.ndarray, circles, boxes) -> tuple[np.ndarray, np.ndarray]:
    """(signed distance (N, M), unit gradient (N, M, 2)) of points pos (N, 1, 2) to each given obstacle
    (_arrays()' layout, whole or gathered), circles first, then boxes."""
    ds, gs = [], []
    for kind, of in ((circles, _circle_distances_normals), (boxes, _box_distances_normals)):
        if kind is not None:
            d, g = of(pos, *kind)
            ds.append(d)
            gs.append(g)
    if not ds:
        return np.zeros((len(pos), 0)), np.zeros((len(pos), 0, 2))
    return np.concatenate(ds, axis=1), np.concatenate(gs, axis=1)


def _sdf_torch_of(p, circles, boxes):
    """_sdf_of in torch, smoothed (sdf_torch): p (..., 1, 2), the obstacles as tensors."""
    import torch

    out = torch.full(p.shape[:-2], float("inf"), device=p.device, dtype=p.dtype)
    if circles is not None:
        out = torch.minimum(out, _circle_distances(p, *circles).min(dim=-1).values)
    if boxes is not None:
        out = torch.minimum(out, _box_distances_torch(p, *boxes).min(dim=-1).values)
    return out


def _circle_distances(p, cc, cr):
    """Signed distance of points p (..., 1, 2) to circles (centres (..., C, 2), radii (..., C))."""
    import torch

    diff = p - cc
    return torch.sqrt((diff * diff).sum(-1) + 1e-12) - cr


def _circle_signed(p: np.ndarray, centers: np.ndarray, radii: np.ndarray) -> np.ndarray:
    """Signed distance (sdf's: the norm of the offset) of points p (..., 1, 2) to circles (centres
    (..., C, 2), radii (..., C))."""
    return np.linalg.norm(p - centers, axis=-1) - radii


def _box_signed(rel: np.ndarray, half: np.ndarray, cos: np.ndarray, sin: np.ndarray) -> np.ndarray:
    """Signed distance to boxes of offsets `rel` (..., B, 2) from their centres, the boxes' half sizes
    (..., B, 2) and the cosine and sine of their yaw (..., B)."""
    # rotate into each box's frame (inverse rotation)
    lx = cos * rel[..., 0] + sin * rel[..., 1]
    ly = -sin * rel[..., 0] + cos * rel[..., 1]
    qx = np.abs(lx) - half[..., 0]
    qy = np.abs(ly) - half[..., 1]
    outside = np.hypot(np.maximum(qx, 0.0), np.maximum(qy, 0.0))
    return outside + np.minimum(np.maximum(qx, qy), 0.0)


def _circle_distances_normals(pos, centers, radii):
    """(signed distance, unit gradient) of points pos (N, 1, 2) to circles (centres (.., C, 2), radii
    (.., C)), as distances_and_normals gives them."""
    rel = pos - centers  # (N, C, 2)
    norm = np.hypot(rel[..., 0], rel[..., 1])
    safe = np.where(norm > 1e-12, norm, 1.0)
    g = np.where((norm > 1e-12)[..., None], rel / safe[..., None], np.array([1.0, 0.0]))
    return norm - radii, g


def _box_distances_normals(pos, centers, half, cos, sin):
    """(signed distance, unit gradient) of points pos (N, 1, 2) to boxes (centres (.., B, 2), half sizes
    (.., B, 2), cosine and sine of their yaw (.., B)), as distances_and_normals gives them."""
    rel = pos - centers
    lx = cos * rel[..., 0] + sin * rel[..., 1]
    ly = -sin * rel[..., 0] + cos * rel[..., 1]
    sx = np.where(lx >= 0, 1.0, -1.0)
    sy = np.where(ly >= 0, 1.0, -1.0)
    qx, qy = np.abs(lx) - half[..., 0], np.abs(ly) - half[..., 1]
    ox, oy = np.maximum(qx, 0.0), np.maximum(qy, 0.0)
    outside = np.hypot(ox, oy)
    safe = np.where(outside > 0, outside, 1.0)
    # outside: toward the point from the nearest surface point; inside: the nearest face's normal
    gx = np.where(outside > 0, sx * ox / safe, np.where(qx >= qy, sx, 0.0))
    gy = np.where(outside > 0, sy * oy / safe, np.where(qx >= qy, 0.0, sy))
    d = outside + np.minimum(np.maximum(qx, qy), 0.0)
    return d, np.stack([cos * gx - sin * gy, sin * gx + cos * gy], axis=-1)  # back to the world


def _box_distances_torch(p, bc, bh, bcos, bsin):
    """Signed distance of points p (..., 1, 2) to boxes (centres (..., B, 2), half sizes (..., B, 2),
    the cosine and sine of their yaw (..., B)): ObstacleField._box_distances' expression, smoothed."""
    import torch

    rel = p - bc
    lx = bcos * rel[..., 0] + bsin * rel[..., 1]
    ly = -bsin * rel[..., 0] + bcos * rel[..., 1]
    qx = lx.abs() - bh[..., 0]
    qy = ly.abs() - bh[..., 1]
    outside = torch.sqrt(qx.clamp(min=0) ** 2 + qy.clamp(min=0) ** 2 + 1e-12)
    inside = torch.maximum(qx, qy).clamp(max=0)
    return outside + inside


@dataclass(frozen=True)
class SdfGrid:
    """SDF sampled on a regular grid: values[i, j] is the SDF at (x0 + j·res, y0 + i·res)."""

    values: np.ndarray  # (H, W)
    origin: tuple[float, float]  # world coordinates of cell (0, 0)
    resolution: float

    def world_to_cell(self, points: np.ndarray) -> np.ndarray:
        """(..., 2) world points → (..., 2) integer (row, col) of the nearest cell."""
        p = np.asarray(points, float)
        col = np.rint((p[..., 0] - self.origin[0]) / self.resolution).astype(int)
        row = np.rint((p[..., 1] - self.origin[1]) / self.resolution).astype(int)
        return np.stack([row, col], axis=-1)

    def cell_to_world(self, cells: np.ndarray) -> np.ndarray:
        c = np.asarray(cells, float)
        return np.stack(
            [self.origin[0] + c[..., 1] * self.resolution, self.origin[1] + c[..., 0] * self.resolution],
            axis=-1,
        )


def closest_pair(points: np.ndarray) -> tuple[int, int, float]:
    """The two closest of points (K ≥ 2, 2): indices i < j and their distance."""
    p = np.asarray(points, float)
    d = np.linalg.norm(p[:, None] - p[None], axis=-1) + np.eye(len(p)) * 1e9
    i, j = np.unravel_index(np.argmin(d), d.shape)
    return int(min(i, j)), int(max(i, j)), float(d[i, j])


def grid_shape(lower, upper, resolution: float) -> tuple[int, int]:
    """(rows, cols) of the grid `grid_axes` makes, computed without making it."""
    return int((upper[1] - lower[1]) / resolution) + 1, int((upper[0] - lower[0]) / resolution) + 1


def grid_axes(lower, upper, resolution: float, who: str = "planning grid") -> tuple[np.ndarray, np.ndarray]:
    """Cell-centre x and y coordinates of a grid covering [lower, upper]; refused in one line, before
    anything is allocated, when it would exceed limits.PLANNING_GRID_CELLS_MAX cells."""
    ny, nx = grid_shape(lower, upper, resolution)
    if nx * ny > limits.PLANNING_GRID_CELLS_MAX:
        raise UserError(
            f"{who}: {upper[0] - lower[0]:.0f} × {upper[1] - lower[1]:.0f} m at {resolution:g} m per cell is "
            f"{nx * ny / 1e6:.0f} M cells, more than the {limits.PLANNING_GRID_CELLS_MAX / 1e6:.0f} M a "
            "planning grid may have; use a coarser resolution or a smaller map"
        )
    xs = np.arange(lower[0], upper[0] + 0.5 * resolution, resolution)
    ys = np.arange(lower[1], upper[1] + 0.5 * resolution, resolution)
    return xs, ys


def rasterize(
    field: ObstacleField,
    lower: tuple[float, float],
    upper: tuple[float, float],
    resolution: float = 0.05,
) -> SdfGrid:
    """Exact SDF at the centres of a grid covering [lower, upper] at `resolution` metres per cell."""
    xs, ys = grid_axes(lower, upper, resolution)
    gx, gy = np.meshgrid(xs, ys)
    values = field.sdf(np.stack([gx, gy], axis=-1))
    return SdfGrid(values=values, origin=(float(xs[0]), float(ys[0])), resolution=resolution)


def segment_points(path: np.ndarray, max_step: float = 0.02) -> np.ndarray:
    """Points along a polyline (T, 2), including the vertices, no farther apart than max_step metres.

    Used to check clearance between waypoints too, not only at them.
    """
    path = np.asarray(path, float)
    seg = np.diff(path, axis=0)
    n = np.maximum(1, np.ceil(np.linalg.norm(seg, axis=1) / max_step).astype(int))
    pts = [path[i] + np.outer(np.arange(k) / k, seg[i]) for i, k in enumerate(n)]
    pts.append(path[-1:])
    return np.concatenate(pts, axis=0)
