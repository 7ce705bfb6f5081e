"""Fit each robot's waypoints with one quintic B-spline on the plan's clock, smoothed within a tolerance.

Used by `simplan.timing`: jitter in a plan blows up the third derivative and with it the timing stretch,
so the spline may pass up to a tolerance from each waypoint; real shape (and straight lines) are kept.
"""

from __future__ import annotations

import numpy as np
from scipy import sparse
from scipy.interpolate import BSpline, make_interp_spline
from scipy.linalg import LinAlgError
from scipy.linalg.lapack import dpbsv


def densify(positions: np.ndarray, sub: int) -> np.ndarray:
    """Each segment cut into `sub` equal pieces (the original waypoints are kept)."""
    if sub == 1:
        return positions
    s = np.arange(sub) / sub
    a, b = positions[:, :-1], positions[:, 1:]
    pts = a[:, :, None] + s[None, None, :, None] * (b - a)[:, :, None]
    return np.concatenate([pts.reshape(positions.shape[0], -1, 2), positions[:, -1:]], axis=1)


def fit_spline(positions, tau, tolerance, start_derivative=None, rest_ends=False) -> BSpline:
    """One vector-valued quintic for all robots (values (N·2,) per τ), knots at the waypoints.
    rest_ends: p' = p'' = 0 at both ends (a plan executed on its own clock starts and stops at rest)."""
    n, horizon, _ = positions.shape
    if tolerance > 0 and start_derivative is None and horizon >= 4:  # fewer: nothing to smooth
        return _smooth(positions, tau, tolerance, fixed=3 if rest_ends else 1)
    y = positions.transpose(1, 0, 2).reshape(horizon, 2 * n)
    zero = np.zeros(2 * n)
    end = [(1, zero), (2, zero)] if rest_ends else [(2, zero), (3, zero)]
    start = end if start_derivative is None else [(1, start_derivative.reshape(-1)), (2, zero)]
    return make_interp_spline(tau, y, k=5, bc_type=(start, end))


def _smooth(positions, tau, tolerance, iterations=16, fixed=1) -> BSpline:
    """Jerk-penalised quintic per robot: min Σ|p(τ_k) − y_k|² + λ∫|p'''|², start and goal exact.

    λ is bisected (log scale, per robot) to the largest value that keeps every waypoint within
    `tolerance`: jitter (which blows up p''' and thus the stretch) goes, real shape stays. Straight
    lines and constant-acceleration arcs have p''' = 0, so they come out unchanged. Everything is
    sparse or banded (bandwidth k = 5), so the cost is linear in the number of waypoints.
    fixed = 3: the first and last three coefficients are the start and the goal, so p' = p'' = 0 there.
    """
    n, horizon, _ = positions.shape
    k = 5
    knots = np.r_[[tau[0]] * (k + 1), tau[1:-1], [tau[-1]] * (k + 1)]
    m = len(knots) - k - 1
    basis = BSpline.design_matrix(tau, knots, k).tocsc()  # (T, M) sparse
    gram = _jerk_gram(knots, k, tau)  # (M, M) sparse: ∫ b_i''' b_j'''
    btb = (basis.T @ basis).tocsc()
    scale = btb.diagonal().sum() / gram.diagonal().sum()
    # Start and goal coefficients are fixed: a clamped spline's end values ARE its end coefficients.
    y = positions.transpose(1, 0, 2).reshape(horizon, 2 * n)
    y0, ye = y[0], y[-1]
    inner = slice(fixed, m - fixed)
    head, tail = list(range(fixed)), list(range(m - fixed, m))

    def ends(matrix):  # the fixed columns' share: (rows, 1) for the start's and for the goal's
        return tuple(matrix[:, cols].toarray().sum(1, keepdims=True) for cols in (head, tail))

    (b0, be), (g0, ge) = ends(basis), ends(gram[inner])
    resid = y - b0 * y0 - be * ye
    rhs_data = basis[:, inner].T @ resid  # (M-2·fixed, 2N)
    rhs_ends = g0 * y0 + ge * ye
    bands_b, bands_g = _upper_bands(btb[inner, inner], k), _upper_bands(gram[inner, inner], k)

    def solve(log_lam):  # per robot, each with its own λ; robots that share a λ share one system
        coef = np.empty((m, 2 * n))
        coef[:fixed], coef[m - fixed :] = y0, ye
        values, group = np.unique(log_lam, return_inverse=True)
        # All λ at once: one block-diagonal banded system (block g: λ_g's matrix, its robots' columns
        # first, zeros after). Banded Cholesky never mixes blocks (the entries between them are 0),
        # so each block's solution is the float its own solve gives, in one LAPACK call.
        size = m - 2 * fixed
        if len(values) == 1:  # one λ for everyone (alike robots): the same system, without the gathers
            lam = scale * 10.0 ** values[0]
            coef[fixed : m - fixed] = _solve_banded_spd(bands_b + lam * bands_g, rhs_data - lam * rhs_ends)
        else:
            cols = [np.flatnonzero(np.repeat(group == g, 2)) for g in range(len(values))]
            # one system per column count: a block padded to the widest block's columns costs those
            # columns' solves (measured, 100 robots: 93 one-robot blocks padded to 12 columns)
            for width in sorted({len(c) for c in cols}):
                same = [g for g in range(len(values)) if len(cols[g]) == width]
                bands = np.empty((k + 1, size * len(same)))
                rhs = np.empty((size * len(same), width))
                for b, g in enumerate(same):
                    lam, rows = scale * 10.0 ** values[g], slice(b * size, (b + 1) * size)
                    bands[:, rows] = bands_b + lam * bands_g
                    rhs[rows] = rhs_data[:, cols[g]] - lam * rhs_ends[:, cols[g]]
                x = _solve_banded_spd(bands, rhs)
                for b, g in enumerate(same):
                    coef[fixed : m - fixed, cols[g]] = x[b * size : (b + 1) * size]
        # The largest waypoint error per robot: np.linalg.norm's sqrt(x² + y²), the root taken of the
        # largest sum only (sqrt is monotone: the same float)
        e = (basis @ coef - y).reshape(horizon, n, 2)
        err = np.sqrt((e[..., 0] * e[..., 0] + e[..., 1] * e[..., 1]).max(axis=0))
        return coef, err

    lo_x, hi_x = np.full(n, -12.0), np.full(n, 6.0)
    best, _ = solve(lo_x)  # ≈ the minimum-jerk interpolant
    for _ in range(iterations):
        mid = (lo_x + hi_x) / 2
        coef, err = solve(mid)
        ok = err <= tolerance
        cols = np.repeat(ok, 2)
        best[:, cols] = coef[:, cols]
        lo_x, hi_x = np.where(ok, mid, lo_x), np.where(ok, hi_x, mid)
    return BSpline(knots, best, k)


def _solve_banded_spd(ab: np.ndarray, b: np.ndarray) -> np.ndarray:
    """scipy.linalg.solveh_banded(ab, b) for float64 upper bands (the same LAPACK pbsv call, without
    the wrapper's checks: the bisection calls it a few hundred times per plan)."""
    _, x, info = dpbsv(ab, b, lower=0)
    if info:
        raise LinAlgError(f"banded solve failed (pbsv info {info})")
    return x


def _jerk_gram(knots, k, tau):
    """Sparse Gram matrix ∫ b_i''' b_j''' dτ of the degree-k B-spline basis on `knots`.

    p''' of coefficients c is a degree-(k−3) spline with coefficients D·c (D: three sparse difference
    steps); its Gram matrix is exact with 4-point Gauss–Legendre per knot interval.
    """
    d, t, deg = None, knots, k
    for _ in range(3):
        m = len(t) - deg - 1
        h = deg / (t[deg + 1 : deg + m] - t[1:m])  # c'_i = deg·(c_{i+1} − c_i) / (t_{i+deg+1} − t_{i+1})
        step = sparse.diags([-h, h], [0, 1], shape=(m - 1, m), format="csr")
        d = step if d is None else step @ d
        t, deg = t[1:-1], deg - 1
    xg, wg = np.polynomial.legendre.leggauss(4)
    lo, hi = tau[:-1, None], tau[1:, None]
    g = ((hi - lo) / 2 * xg + (hi + lo) / 2).ravel()
    w = ((hi - lo) / 2 * wg).ravel()
    b2 = BSpline.design_matrix(g, t, deg).tocsr()
    return (d.T @ (b2.T @ sparse.diags(w) @ b2) @ d).tocsc()


def _upper_bands(a, u: int) -> np.ndarray:
    """Symmetric banded (sparse) matrix in LAPACK upper storage, what solveh_banded takes."""
    ab = np.zeros((u + 1, a.shape[0]))
    for d in range(u + 1):
        ab[u - d, d:] = a.diagonal(d)
    return ab
