"""Where higher-priority robots are, in space-time: the padded occupancy grid and the reservation table.

Every planned robot goes into the table: boolean arrays over (t, row, col) with its disc rasterised at its
exact world waypoint at each integer step (cell centres) and at each half step (on a half-cell lattice:
the midpoint of any move lies on it). A move of a lower-priority robot is legal when neither its end cell
nor its midpoint is reserved, i.e. its centre stays ≥ R from every higher-priority robot at t, t + ½ and
t + 1. Both move linearly, so their squared distance is a convex quadratic in time; R = √(D² + e²/16)
(e the largest relative displacement in one step) makes the separation ≥ D = 2·radius + margin along the
whole segment, not only at the samples: vertex, swap and edge conflicts all caught. After its last
waypoint a robot stays at its goal forever, so its disc stays reserved from then on.
"""

from __future__ import annotations

import math

import numpy as np

from planners.data.astar import SQRT2
from simplan import limits
from simplan.errors import UserError
from simplan.geometry import SdfGrid

# (d_row, d_col, cost in cells) of one step; the wait first
_MOVES = ((0, 0, 1.0),) + tuple(
    (dr, dc, SQRT2 if dr and dc else 1.0) for dr in (-1, 0, 1) for dc in (-1, 0, 1) if dr or dc
)


def cell_of(sdf: SdfGrid, point) -> tuple[int, int]:
    """The grid cell (row, col) holding a world point, clamped into the grid."""
    r, c = sdf.world_to_cell(np.asarray(point, float))
    h, w = sdf.values.shape
    return int(np.clip(r, 0, h - 1)), int(np.clip(c, 0, w - 1))


class Grid:
    """The inflated occupancy grid with a blocked border ring (no bounds checks in the search)."""

    def __init__(self, sdf: SdfGrid, free: np.ndarray):
        self.sdf, self.res = sdf, sdf.resolution
        h, w = free.shape
        self.shape, self.hp, self.wp = (h, w), h + 2, w + 2
        pad = np.zeros((self.hp, self.wp), bool)
        pad[1:-1, 1:-1] = free
        self.free = free
        self.ok = pad.ravel().tolist()
        # world (x, y) of padded cell (0, 0): one cell below and left of the sdf grid's origin
        self.origin = (sdf.origin[0] - self.res, sdf.origin[1] - self.res)
        rows, cols = np.divmod(np.arange(self.hp * self.wp), self.wp)
        self.centres = np.stack([self.origin[0] + cols * self.res, self.origin[1] + rows * self.res], 1)
        # a cell's index on the half-cell lattice (2·hp × 2·wp): a move's midpoint is dbl[u] + the move's
        # lattice offset, whatever the move
        self.dbl = (2 * rows * 2 * self.wp + 2 * cols).tolist()
        self.moves = self._legal_moves(pad)

    def _legal_moves(self, pad: np.ndarray) -> list[tuple]:
        """Per padded cell: the (neighbour, cost in cells, half-lattice offset) of every legal move, the
        wait first, 8-connected without corner cutting (as planners/data/astar.py), built once."""
        h, w = pad.shape
        cells = pad.ravel()
        legal = []
        for dr, dc, cost in _MOVES:
            ok = np.zeros_like(pad)
            rows = slice(max(0, -dr), h - max(0, dr))
            cols = slice(max(0, -dc), w - max(0, dc))
            ok[rows, cols] = (
                pad[rows, cols] & pad[rows.start + dr : rows.stop + dr, cols.start + dc : cols.stop + dc]
            )
            if dr and dc:  # both side cells free
                ok[rows, cols] &= pad[rows.start + dr : rows.stop + dr, cols]
                ok[rows, cols] &= pad[rows, cols.start + dc : cols.stop + dc]
            legal.append((ok.ravel() & cells, dr * w + dc, cost, dr * 2 * w + dc))
        out = [() for _ in range(h * w)]
        for u in np.flatnonzero(cells).tolist():
            out[u] = tuple((u + off, cost, eoff) for ok, off, cost, eoff in legal if ok[u])
        return out

    def index(self, cell) -> int:
        """Padded flat index of an (unpadded) (row, col) cell."""
        return (int(cell[0]) + 1) * self.wp + int(cell[1]) + 1


def refuse_oversized(hp: int, wp: int, steps: int, res: float) -> None:
    """One line, before any allocation, when the search's per-cell lists (~1.4 kB a cell) or the
    space-time tables (5 bytes a cell and step) would pass their limits."""
    hint = (
        f"plan it with a coarser resolution (planner option resolution, now {res:g} m), another planner "
        "(e.g. orca-bias) or a smaller map"
    )
    if hp * wp > limits.SEARCH_GRID_CELLS_MAX:
        raise UserError(
            f"prioritized-astar: its grid would have {hp * wp / 1e6:.1f} M cells ({hp} × {wp}), more than "
            f"{limits.SEARCH_GRID_CELLS_MAX / 1e6:g} M; {hint}"
        )
    need = 5 * steps * hp * wp  # vertex table + the edge table on the half-cell lattice (4×)
    if need > limits.SPACETIME_BYTES_MAX:
        raise UserError(
            f"prioritized-astar: its space-time tables would take {need / 2**30:.1f} GiB ({hp} × {wp} "
            f"cells × {steps} steps), more than {limits.SPACETIME_BYTES_MAX / 2**30:.0f} GiB; {hint}"
        )


class ReservationTable:
    """Where higher-priority robots are, in space-time: per step t, the cells (and half-cell lattice
    points, at t + ½) whose centre lies closer than `radius` to a reserved robot."""

    def __init__(self, grid: Grid, radius: float, capacity: int = 64):
        self.grid, self.radius = grid, float(radius)
        self.paths: list[np.ndarray] = []  # reserved world trajectories, each (T_i, 2)
        self._allocate(capacity)

    def _allocate(self, capacity: int) -> None:
        """Tables in bytearrays with numpy views on them: numpy stamps them, the search reads the bytes
        directly (no per-search copy of the whole space-time table)."""
        hp, wp = self.grid.hp, self.grid.wp
        refuse_oversized(hp, wp, capacity, self.grid.res)
        self.vertex_bytes = bytearray(capacity * hp * wp)
        self.edge_bytes = bytearray(capacity * 4 * hp * wp)
        # [t]: positions at t; [t]: positions at t + ½ (half-cell lattice)
        self.vertex = np.frombuffer(self.vertex_bytes, bool).reshape(capacity, hp, wp)
        self.edge = np.frombuffer(self.edge_bytes, bool).reshape(capacity, 2 * hp, 2 * wp)

    @property
    def capacity(self) -> int:
        return self.vertex.shape[0]

    def last_move(self) -> int:
        """Step from which every reserved robot rests at its last waypoint (the world is static)."""
        return max((len(p) - 1 for p in self.paths), default=0)

    def grow(self, capacity: int) -> None:
        """Extend the time axis; every reserved robot rests in the added steps (copy of the last one)."""
        old = self.capacity
        if capacity > old:
            vertex, edge = self.vertex, self.edge
            self._allocate(capacity)
            self.vertex[:old], self.vertex[old:] = vertex, vertex[-1]
            self.edge[:old], self.edge[old:] = edge, edge[-1]

    def padded(self, length: int) -> np.ndarray:
        """(M, length, 2) reserved trajectories, each resting at its end."""
        return np.stack([np.concatenate([p, np.repeat(p[-1:], length - len(p), 0)]) for p in self.paths])

    def reserve(self, path: np.ndarray) -> None:
        path = np.asarray(path, float)
        if len(path) + 1 > self.capacity:  # the last step must have every robot at rest
            self.grow(max(len(path) + 1, 2 * self.capacity))
        self.paths.append(path)
        full = np.concatenate([path, np.repeat(path[-1:], self.capacity + 1 - len(path), 0)])
        self._stamp(self.vertex, full[: self.capacity], self.grid.res)
        self._stamp(self.edge, 0.5 * (full[:-1] + full[1:]), 0.5 * self.grid.res)

    def _stamp(self, table: np.ndarray, points: np.ndarray, spacing: float) -> None:
        """Mark, for every t, the lattice points of table[t] within `radius` of points[t] (all t at once)."""
        k = int(math.ceil(self.radius / spacing)) + 1
        off = np.arange(-k, k + 1)
        ox, oy = self.grid.origin
        ci = np.rint((points - (ox, oy)) / spacing).astype(int)  # (T, 2) nearest (col, row)
        rows = ci[:, 1, None, None] + off[None, :, None]
        cols = ci[:, 0, None, None] + off[None, None, :]
        dx = ox + cols * spacing - points[:, 0, None, None]
        dy = oy + rows * spacing - points[:, 1, None, None]
        hit = (dx * dx + dy * dy < self.radius**2) & (rows >= 0) & (cols >= 0)
        hit &= (rows < table.shape[1]) & (cols < table.shape[2])
        t, rows, cols = np.broadcast_arrays(np.arange(len(points))[:, None, None], rows, cols)
        table[t[hit], rows[hit], cols[hit]] = True

    def vertex_blocked(self, t: int, cell) -> bool:
        """Is (unpadded) cell (row, col) too close to a reserved robot at step t?"""
        return bool(self.vertex[min(t, self.capacity - 1), int(cell[0]) + 1, int(cell[1]) + 1])

    def move_blocked(self, t: int, cell, to) -> bool:
        """Is the move cell → to over steps t → t + 1 too close to a reserved robot (at t + ½ or t + 1)?"""
        t = min(t, self.capacity - 2)
        mid = (int(cell[0]) + int(to[0]) + 2, int(cell[1]) + int(to[1]) + 2)
        return bool(self.edge[t][mid]) or self.vertex_blocked(t + 1, to)
