"""Homotopy classes of planar paths among obstacles: on which side of each obstacle a path passes.

For a path p(0..T) and an obstacle centre c, the angle that p(t) − c sweeps along the path is exact for a
polyline (each segment that misses c subtends less than π, so its increment is atan2(cross, dot) of its end
vectors). Two paths with the same ends lie on the same side of c exactly when they sweep the same angle, and
the two simple ways round differ by 2π, so the sweep's sign names the side: + the path winds
counter-clockwise about c (c on its left), − clockwise (c on its right). A path through c has no side (0).
One sign per obstacle is the path's class; paths that go fully round an obstacle (|sweep| > 2π) are
counted by `looped`.
"""

from __future__ import annotations

import numpy as np

THROUGH_M = 1e-9  # a segment closer than this to a centre passes through it: no side


def swept_angles(paths: np.ndarray, centres: np.ndarray) -> np.ndarray:
    """Signed angle (rad) that p − c sweeps along each path: paths (M, T, 2), centres (O, 2) → (M, O);
    NaN where a path passes through a centre."""
    p = np.asarray(paths, float)[:, :, None, :] - np.asarray(centres, float)[None, None]  # (M, T, O, 2)
    a, b = p[:, :-1], p[:, 1:]
    cross = a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
    dot = (a * b).sum(-1)
    total = np.arctan2(cross, dot).sum(1)
    # distance from the centre to each segment: zero (within THROUGH_M) means no side is defined
    e = b - a
    ee = (e * e).sum(-1)
    s = np.clip(-(a * e).sum(-1) / np.where(ee > 0, ee, 1.0), 0.0, 1.0)
    closest = np.linalg.norm(a + s[..., None] * e, axis=-1).min(1)
    return np.where(closest > THROUGH_M, total, np.nan)


def sides(paths: np.ndarray, centres: np.ndarray) -> np.ndarray:
    """(M, O) int: +1 centre on the path's left (counter-clockwise sweep), −1 on its right, 0 through it."""
    theta = swept_angles(paths, centres)
    return np.where(np.isnan(theta), 0, np.sign(np.nan_to_num(theta))).astype(int)


def looped(paths: np.ndarray, centres: np.ndarray) -> np.ndarray:
    """(M, O) bool: the path goes fully round the centre at least once (|sweep| > 2π)."""
    return np.abs(np.nan_to_num(swept_angles(paths, centres))) > 2 * np.pi


def class_labels(paths: np.ndarray, centres: np.ndarray) -> list[str]:
    """One label per path: a character per obstacle, '+' (centre on the left), '-' (right), '0' (through)."""
    chars = np.array(["-", "0", "+"])
    return ["".join(row) for row in chars[sides(paths, centres) + 1]]


def class_shares(labels: list[str]) -> dict[str, float]:
    """Share of each label, largest first."""
    values, counts = np.unique(np.asarray(labels), return_counts=True)
    order = np.argsort(-counts, kind="stable")
    return {str(values[i]): float(counts[i] / len(labels)) for i in order}


def entropy_bits(labels: list[str]) -> float:
    """Shannon entropy of the label distribution (bits): 0 when every path is in one class."""
    q = np.array(list(class_shares(labels).values()))
    return float(-(q * np.log2(q)).sum()) + 0.0
