"""Which obstacles can come within a distance of each tile of the plane: the torch SDF below a cap.

The planner's clearance costs are hinges, max(0, d_safe − D(x))², so where D(x) ≥ d_safe its value does
not matter: only obstacles within d_safe of a point can change the cost there. On a grid map of a
thousand boxes the full SDF (every point against every box, forwards and backwards) was most of the
default planner's time (Berlin_1_256, 1158 boxes: 52 of 90 s, docs/qa.md). Here the plane is cut into
square tiles and each tile lists the obstacles whose bounding box, grown by the cap and a margin,
meets it; a point is measured against its tile's obstacles only.

Exact where it matters: an obstacle within the cap of a point has its grown bounding box around that
point, so it is in the point's tile list, and the smallest of the listed distances is the very float the
full SDF gives (the same elementwise expression per obstacle, in the same order; min is exact). Where
the full SDF is ≥ the cap the value here is ≥ the cap too (a min over fewer obstacles, or a far
sentinel where a tile lists none). Points outside the tiled area take the nearest border tile: they are
farther than the cap from every obstacle.
"""

from __future__ import annotations

import math

import numpy as np

TILES_FROM = 64  # obstacles: fewer are measured all at once (the tiles' gathers cost more there)
MARGIN_M = 0.01  # bounding boxes are grown by the cap and this (float rounding of the test itself; also the plan check's)
TILES_MAX = 1 << 16  # tiles at most: a larger map gets larger tiles
ENTRIES_MAX = 1 << 22  # (obstacle, tile) entries at most (big obstacles overlapping): else measured whole
SENTINEL_M = 1e9  # where the padded entries of a tile's list sit (farther than any cap)


class ObstacleTiles:
    """The tile lists of one obstacle field for one cap: per tile the indices (ascending) of its
    circles and of its boxes, padded with the index of a far sentinel (both None where the lists would
    hold more than ENTRIES_MAX entries: big obstacles over many tiles; the field is then measured whole)."""

    def __init__(self, field, cap: float):
        self.cap = float(cap)
        reach = self.cap + MARGIN_M
        lo, hi = field.bounding_boxes()
        lo, hi = lo - reach, hi + reach
        self.origin = lo.min(axis=0)
        span = np.maximum(hi.max(axis=0) - self.origin, 1e-9)
        side = max(2.0 * reach, 0.5)
        if math.ceil(span[0] / side) * math.ceil(span[1] / side) > TILES_MAX:
            side = math.sqrt(span[0] * span[1] / TILES_MAX) * 1.01
        self.side = side
        self.shape = (max(1, math.ceil(span[0] / side)), max(1, math.ceil(span[1] / side)))
        first = np.floor((lo - self.origin) / side).astype(np.int64)
        last = np.floor((hi - self.origin) / side).astype(np.int64)
        first = np.clip(first, 0, np.array(self.shape) - 1)
        last = np.clip(last, 0, np.array(self.shape) - 1)
        entries = int(((last - first + 1)[:, 0] * (last - first + 1)[:, 1]).sum())
        if entries > ENTRIES_MAX:
            self.circles = self.boxes = None
            return
        nc = len(field.circle_radii)
        self.circles = self._lists(first[:nc], last[:nc])
        self.boxes = self._lists(first[nc:], last[nc:])

    def _lists(self, first: np.ndarray, last: np.ndarray) -> np.ndarray:
        """(tiles, K) obstacle indices per tile, ascending, padded with len(obstacles) (the sentinel).
        first/last: each obstacle's first and last tile (x, y), inclusive."""
        tiles, count = self.shape[0] * self.shape[1], len(first)
        size = last - first + 1  # (M, 2) tiles along x and y
        per = size[:, 0] * size[:, 1]
        k = np.repeat(np.arange(count), per)  # every (obstacle, tile) entry, obstacles ascending
        r = np.arange(len(k)) - np.repeat(np.cumsum(per) - per, per)  # the entry's place in its rectangle
        tile = (first[k, 0] + r // size[k, 1]) * self.shape[1] + first[k, 1] + r % size[k, 1]
        order = np.argsort(tile, kind="stable")  # by tile, obstacles still ascending within one
        tile, k = tile[order], k[order]
        counts = np.bincount(tile, minlength=tiles)
        out = np.full((tiles, max(int(counts.max(initial=0)), 1)), count, np.int64)
        out[tile, np.arange(len(tile)) - np.repeat(np.cumsum(counts) - counts, counts)] = k
        return out

    def tile_index(self, points: np.ndarray) -> np.ndarray:
        """Tile index of each point (P, 2) (outside the tiled area: the nearest border tile)."""
        cell = np.floor((points - self.origin) / self.side)
        ix = np.clip(cell[:, 0], 0, self.shape[0] - 1).astype(np.int64)
        iy = np.clip(cell[:, 1], 0, self.shape[1] - 1).astype(np.int64)
        return ix * self.shape[1] + iy
