"""Shortest 8-connected grid paths on the occupancy grid inflated by the robot radius.

Moves cost 1 (side) or √2 (diagonal) cells; a diagonal move needs both side cells free, so a path never
squeezes between two blocked cells that touch at a corner. pyastar2d was checked and not used: with
diagonals on it charges them the same as side moves (Chebyshev metric), so its paths zigzag.

Two exact searches, same move rules, same costs (tests compare both with brute force):
- `astar(free, start, goal)`: one-to-one A* (heapq, octile heuristic, admissible and consistent);
- `GridGraph(free).search(start)`: one-to-all Dijkstra in C (scipy.sparse.csgraph). The dataset uses
  it because one search from a start serves every goal drawn for it, and its cost does not depend on
  how trapped the goal is (A* in Python expands thousands of cells in cluttered worlds).
"""

from __future__ import annotations

import heapq
import math

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

SQRT2 = math.sqrt(2.0)
# (d_row, d_col, cost); the other four moves are these reversed
_HALF_MOVES = ((0, 1, 1.0), (1, 0, 1.0), (1, 1, SQRT2), (1, -1, SQRT2))


def inflated_free(sdf_values: np.ndarray, clearance: float) -> np.ndarray:
    """Cells whose centre is farther than `clearance` (robot radius + margin) from every obstacle."""
    return sdf_values > clearance


class GridGraph:
    """The free cells of one occupancy grid as a sparse graph, built once and searched from many starts."""

    def __init__(self, free: np.ndarray):
        self.free = np.asarray(free, bool)
        self.shape = h, w = self.free.shape
        # CSR built directly, node-major with the 8 moves in increasing index offset, so the column
        # indices come out sorted (a COO→CSR conversion costs more than the search itself)
        pad = np.zeros((h + 2, w + 2), bool)
        pad[1:-1, 1:-1] = self.free
        idx = np.arange(h * w).reshape(h, w)
        moves = sorted(
            ((dr, dc, cost) for dr0, dc0, cost in _HALF_MOVES for dr, dc in ((dr0, dc0), (-dr0, -dc0))),
            key=lambda m: m[0] * w + m[1],
        )

        def shifted(dr, dc):
            return pad[1 + dr : 1 + dr + h, 1 + dc : 1 + dc + w]

        ok = np.stack(
            [
                self.free & shifted(dr, dc) & (shifted(dr, 0) & shifted(0, dc) if dr and dc else True)
                for dr, dc, _ in moves
            ],
            axis=-1,
        ).reshape(h * w, 8)
        nbr = idx.reshape(-1, 1) + np.array([dr * w + dc for dr, dc, _ in moves])
        cost = np.broadcast_to(np.array([c for _, _, c in moves]), nbr.shape)
        indptr = np.concatenate([[0], np.cumsum(ok.sum(axis=1))])
        n = h * w
        self.matrix = csr_matrix((cost[ok], nbr[ok], indptr), shape=(n, n))

    def search(self, start: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
        """Cost (cells, inf where unreachable) and predecessor of every cell from `start`, both (H, W)."""
        s = int(np.ravel_multi_index(start, self.shape))
        dist, pred = dijkstra(self.matrix, directed=True, indices=s, return_predecessors=True)
        return dist.reshape(self.shape), pred.reshape(self.shape)

    def path(self, dist: np.ndarray, pred: np.ndarray, goal: tuple[int, int]) -> np.ndarray | None:
        """(K, 2) integer (row, col) cells from the search's start to `goal`, or None if unreachable."""
        if not np.isfinite(dist[goal]):
            return None
        flat = pred.ravel()
        cells = [int(np.ravel_multi_index(goal, self.shape))]
        while flat[cells[-1]] >= 0:
            cells.append(int(flat[cells[-1]]))
        return np.stack(np.unravel_index(np.array(cells[::-1]), self.shape), axis=1)


def path_cost(cells: np.ndarray) -> float:
    """Cost in cells of a path of grid cells (sum of 1 and √2 steps)."""
    steps = np.abs(np.diff(cells, axis=0)).sum(axis=1)
    return float(np.where(steps == 2, SQRT2, 1.0).sum())


def astar(free: np.ndarray, start: tuple[int, int], goal: tuple[int, int]) -> np.ndarray | None:
    """One-to-one A* with the octile heuristic; (K, 2) cells start→goal, or None if unreachable."""
    free = np.asarray(free, bool)
    h, w = free.shape
    if not (free[start] and free[goal]):
        return None
    wp = w + 2  # padded width: a blocked border ring removes bounds checks from the inner loop
    pad = np.zeros((h + 2, wp), bool)
    pad[1:-1, 1:-1] = free
    ok = pad.ravel().tolist()
    s = (start[0] + 1) * wp + start[1] + 1
    g = (goal[0] + 1) * wp + goal[1] + 1
    gr, gc = divmod(g, wp)
    moves = [
        (dr * wp + dc, cost, dr * wp, dc)
        for dr0, dc0, cost in _HALF_MOVES
        for dr, dc in ((dr0, dc0), (-dr0, -dc0))
    ]
    cost = {s: 0.0}
    parent = {s: -1}
    closed = set()
    heap = [(0.0, 0.0, s)]
    while heap:
        _, _, u = heapq.heappop(heap)
        if u == g:
            break
        if u in closed:
            continue
        closed.add(u)
        cu = cost[u]
        for off, step, side_r, side_c in moves:
            v = u + off
            if not ok[v] or v in closed:
                continue
            if side_r and side_c and not (ok[u + side_r] and ok[u + side_c]):
                continue
            nc = cu + step
            if nc < cost.get(v, math.inf):
                cost[v] = nc
                parent[v] = u
                r, c = divmod(v, wp)
                dr, dc = abs(r - gr), abs(c - gc)
                octile = max(dr, dc) + (SQRT2 - 1.0) * min(dr, dc)
                # f rounded so float noise does not hide ties, which then go deeper first (5x fewer
                # expansions in free space). Exact: two path costs a + b√2 differ by more than 1e-4
                # on grids under ~1000 cells a side.
                heapq.heappush(heap, (round(nc + octile, 6), -nc, v))
    if g not in parent:
        return None
    cells = [g]
    while parent[cells[-1]] >= 0:
        cells.append(parent[cells[-1]])
    flat = np.array(cells[::-1])
    return np.stack([flat // wp - 1, flat % wp - 1], axis=1)
