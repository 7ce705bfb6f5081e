"""Segments that certainly pass through an obstacle, found without asking RVO2 (orca.Roadmap).

ORCA's visibility roadmap asks RVO2 about every pair of its nodes: on a grid map of a thousand boxes
(Berlin_1_256: 2,500 nodes) that is 3.2 M queries, 22 of the default planner's 36 s there (docs/qa.md).
Most of those segments run straight through buildings. A segment between two points outside every
polygon that passes through a polygon's interior crosses into it through one of its edges, and RVO2's
visibility query refuses such a segment (the edge's ends lie on both sides of the segment, or within
the query radius of its line). So a segment with a point deep inside an obstacle is invisible for
RVO2 too, and only the others are asked.

The interiors are rasterised once: a cell is marked where it lies wholly inside an axis-aligned box (or
the square inscribed in a circle) shrunk by DEEP_M, so a sample point in a marked cell is inside the
obstacle by at least that (RVO2's float arithmetic cannot put it outside); rotated boxes are not marked
(their segments are asked). Samples are taken at the midpoint, then the quarters, eighths, … of the
segments still open, up to LEVELS halvings.
"""

from __future__ import annotations

import math

import numpy as np

DEEP_M = 0.01  # a marked cell is at least this far inside its obstacle
CELL_M = 0.1  # raster cell side (larger on large maps: at most CELLS_MAX cells)
CELLS_MAX = 1 << 24
LEVELS = 5  # halvings of the segments: samples at k / 2**LEVELS


class InteriorRaster:
    """Cells wholly inside an axis-aligned box or a circle's inscribed square, by DEEP_M."""

    def __init__(self, field):
        lo, hi = [], []  # the marked rectangles
        for c, h, cos, sin in zip(field.box_centers, field.box_half, field.box_cos, field.box_sin):
            if sin == 0.0 and abs(cos) == 1.0:  # (a yaw of 0 or π: axis-aligned)
                lo.append(c - h + DEEP_M)
                hi.append(c + h - DEEP_M)
        for c, r in zip(field.circle_centers, field.circle_radii):
            s = r / math.sqrt(2.0)
            lo.append(c - s + DEEP_M)
            hi.append(c + s - DEEP_M)
        keep = [k for k in range(len(lo)) if np.all(hi[k] > lo[k])]
        self.empty = not keep
        if self.empty:
            return
        lo, hi = np.array([lo[k] for k in keep]), np.array([hi[k] for k in keep])
        self.origin = lo.min(axis=0)
        span = hi.max(axis=0) - self.origin
        cell = max(CELL_M, math.sqrt(float(span[0] * span[1]) / CELLS_MAX) * 1.01)
        self.cell = cell
        shape = (int(math.ceil(span[0] / cell)) + 1, int(math.ceil(span[1] / cell)) + 1)
        self.bits = np.zeros(shape, bool)
        # cells [i·cell, (i+1)·cell) wholly inside [lo, hi]: i from ceil(lo/cell) to floor(hi/cell) − 1
        first = np.ceil((lo - self.origin) / cell).astype(np.int64)
        last = np.floor((hi - self.origin) / cell).astype(np.int64)  # exclusive
        for (x0, y0), (x1, y1) in zip(first, last):
            if x1 > x0 and y1 > y0:
                self.bits[x0:x1, y0:y1] = True

    def inside(self, points: np.ndarray) -> np.ndarray:
        """Whether each point (K, 2) lies in a marked cell."""
        idx = np.floor((points - self.origin) / self.cell).astype(np.int64)
        ok = (idx >= 0).all(axis=1) & (idx[:, 0] < self.bits.shape[0]) & (idx[:, 1] < self.bits.shape[1])
        out = np.zeros(len(points), bool)
        out[ok] = self.bits[idx[ok, 0], idx[ok, 1]]
        return out

    def blocked(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Whether each segment a → b ((K, 2) each) has a sample point in a marked cell."""
        out = np.zeros(len(a), bool)
        if self.empty or not len(a):
            return out
        open_ = np.arange(len(a))
        for level in range(1, LEVELS + 1):
            step = 2**level
            for k in range(1, step, 2):  # the new samples of this halving
                if not len(open_):
                    return out
                hit = self.inside(a[open_] + (k / step) * (b[open_] - a[open_]))
                out[open_[hit]] = True
                open_ = open_[~hit]
        return out
