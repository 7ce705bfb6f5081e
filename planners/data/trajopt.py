"""Smooth a grid path into a trajectory with obstacle clearance, then prove it collision-free.

The A* path hugs the inflated obstacles and turns in 45° steps. We resample it to T points by arc length
and minimise, over the interior waypoints (endpoints fixed), with scipy's L-BFGS-B:

    w_acc · Σ ‖Δ²x‖² / s0²  +  w_vel · Σ ‖Δx‖² / ((n−1) s0²)  +  w_clear · Σ max(0, d_safe − sdf(x[i]))²

with s0 = A* length / (n − 1): scale-free turning² plus (length / A* length)², so a hook costs as much
on a 3 m path as on a 15 m one. Its minimum is the evenly spaced straight line, which free-space paths
become. The SDF is the world's raster, bilinearly interpolated (value and gradient), which is
cheap whatever the obstacle count. The penalty only sees waypoints, so the result is then checked with
the exact analytic SDF densely along every segment; callers fall back or reject when it fails.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy.optimize import minimize

from simplan.geometry import ObstacleField, SdfGrid, segment_points


@dataclass(frozen=True)
class TrajoptConfig:
    w_acc: float = 1.0  # on Σ turning² (rad²): Σ‖Δ²x‖² / s0²
    w_vel: float = 1.0  # on (length / A* length)² for even spacing: Σ‖Δx‖² · (n−1) / L0²
    w_clear: float = 10.0  # on Σ max(0, d_safe − sdf)² (m²)
    safe_margin: float = 0.35  # d_safe = robot_radius + safe_margin: the clearance the optimiser aims for
    max_iter: int = 300
    ftol: float = 1e-7


def resample(path: np.ndarray, n: int) -> np.ndarray:
    """n points evenly spaced by arc length along the polyline `path` (K, 2); endpoints kept exactly."""
    path = np.asarray(path, float)
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(path, axis=0), axis=1))])
    if s[-1] == 0.0:
        return np.repeat(path[:1], n, axis=0)
    t = np.linspace(0.0, s[-1], n)
    out = np.stack([np.interp(t, s, path[:, 0]), np.interp(t, s, path[:, 1])], axis=1)
    out[0], out[-1] = path[0], path[-1]
    return out


def arc_length(path: np.ndarray) -> float:
    return float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum())


def bilinear(grid: SdfGrid, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """SDF raster value (N,) and gradient (N, 2) at world points (N, 2); clamped at the grid border."""
    v = grid.values
    h, w = v.shape
    fx = np.clip((points[:, 0] - grid.origin[0]) / grid.resolution, 0.0, w - 1.000001)
    fy = np.clip((points[:, 1] - grid.origin[1]) / grid.resolution, 0.0, h - 1.000001)
    j, i = fx.astype(int), fy.astype(int)
    tx, ty = fx - j, fy - i
    v00, v01, v10, v11 = v[i, j], v[i, j + 1], v[i + 1, j], v[i + 1, j + 1]
    val = (v00 * (1 - tx) + v01 * tx) * (1 - ty) + (v10 * (1 - tx) + v11 * tx) * ty
    gx = ((v01 - v00) * (1 - ty) + (v11 - v10) * ty) / grid.resolution
    gy = ((v10 - v00) * (1 - tx) + (v11 - v01) * tx) / grid.resolution
    return val, np.stack([gx, gy], axis=1)


def clearance(path: np.ndarray, field: ObstacleField, max_step: float = 0.02) -> float:
    """Smallest exact SDF along the polyline, sampled every `max_step` m (inf without obstacles)."""
    if len(field) == 0:
        return float("inf")
    return float(field.sdf(segment_points(path, max_step)).min())


@lru_cache(maxsize=8)
def _smooth_basis(m: int, w_acc: float, w_vel: float) -> np.ndarray:
    """R⁻¹ for the Cholesky factor R of B = w_acc·D2ᵀD2 + w_vel/(m+1)·D1ᵀD1 on m interior points.

    D2 (D1) maps the interior points to the second (first) differences of the whole path, the fixed
    endpoints entering as constants. The smoothness cost is (z − line)ᵀ B (z − line) / s0², s0 the A*
    path's length over the n − 1 segments, which makes it scale-free: Σ turning² (rad²) plus
    (length / A* length)². Its minimum is the evenly spaced straight line. It is a badly conditioned
    quadratic (condition ~m⁴, plain L-BFGS needs thousands of steps); in y = R (z − line) / s0 it is
    exactly ‖y‖², so L-BFGS only has to resolve the clearance term — the metric CHOMP uses.
    Without the length part, far-away smooth loops cost less than a tight turn round an obstacle.
    """
    d2 = -2.0 * np.eye(m) + np.eye(m, k=1) + np.eye(m, k=-1)
    d1 = np.eye(m + 1, m) - np.eye(m + 1, m, k=-1)
    r = np.linalg.cholesky(w_acc * d2.T @ d2 + w_vel / (m + 1) * d1.T @ d1).T  # upper: B = RᵀR
    return np.linalg.inv(r)


def optimize(
    path: np.ndarray, grid: SdfGrid, robot_radius: float, cfg: TrajoptConfig, n_points: int
) -> np.ndarray:
    """Smoothed (n_points, 2) trajectory from `path` (K, 2) world metres; endpoints stay exactly put."""
    x0 = resample(path, n_points)
    start, goal = x0[0].copy(), x0[-1].copy()
    m = n_points - 2
    line = start + np.linspace(0.0, 1.0, n_points)[1:-1, None] * (goal - start)  # (m, 2)
    s0 = max(arc_length(path) / (n_points - 1), 1e-9)
    basis = s0 * _smooth_basis(m, cfg.w_acc, cfg.w_vel)  # z = line + basis @ y
    d_safe = robot_radius + cfg.safe_margin

    def cost(y: np.ndarray):
        y = y.reshape(m, 2)
        z = line + basis @ y
        val, grad = bilinear(grid, z)
        viol = np.maximum(0.0, d_safe - val)
        f = float((y * y).sum()) + cfg.w_clear * float((viol * viol).sum())
        g = 2.0 * y - basis.T @ (2.0 * cfg.w_clear * viol[:, None] * grad)
        return f, g.ravel()

    y0 = np.linalg.solve(basis, x0[1:-1] - line)
    options = {"maxiter": cfg.max_iter, "ftol": cfg.ftol}
    res = minimize(cost, y0.ravel(), jac=True, method="L-BFGS-B", options=options)
    z = line + basis @ res.x.reshape(m, 2)
    return np.concatenate([start[None], z, goal[None]])
