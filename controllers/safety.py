"""Reactive collision avoidance at control rate: a control-barrier-function safety filter on accelerations.

The planner cannot react to a shove within 10 ms; this layer can. Every control step it takes the
tracking controller's acceleration command u_nom (N, 2) and returns, per robot, the command closest to
it (min ‖u − u_nom‖², ‖u‖ ≤ a_max) that keeps every nearby pair able to brake in time.

Robot–robot barrier (Wang, Ames, Egerstedt 2017, "Safety barrier certificates for collisions-free
multirobot systems"), double integrator p̈ = u, Δp = p_i − p_j, Δv = v_i − v_j, d = ‖Δp‖, n = Δp/d:

    h_ij = sqrt(2·α·(d − Ds)) + n·Δv          Ds = 2·radius + margin, α = a_i,max + a_j,max

h ≥ 0 says: braking at the combined authority α stops the pair before d = Ds. Enforcing
ḣ + γ·h³ ≥ 0 keeps it so; with ḋ = n·Δv,

    ḣ = α·ḋ / sqrt(2·α·(d − Ds)) + (‖Δv‖² − ḋ²)/d + n·(u_i − u_j)

so the constraint is one half-plane in (u_i, u_j): n·(u_i − u_j) ≥ c_ij. Decentralised, equal
responsibility (equal authorities): robot i gets n·u_i ≥ c_ij/2, robot j gets −n·u_j ≥ c_ij/2, whose
sum is the pair constraint. Each robot then solves its own 2D QP.

Static obstacles: the same barrier with d − Ds replaced by sdf(p) − radius − margin (per obstacle,
exact distance and gradient of circles and rotated boxes), α = a_max, full responsibility on the
robot. The curvature term vᵀ·∇²sdf·v is left out: it is ≥ 0 outside a convex obstacle, so dropping it
only makes the constraint stricter. Stopped robots (`skip`) are static obstacles too: they are not
filtered, and the other robot of the pair takes the whole constraint with α = a_max.

Degenerate cases: inside the margin (d ≤ Ds, h undefined) the robot is commanded maximal separation
along n (coincident centres: along ±x by index, so the pair splits); if the QP is infeasible, maximal
acceleration along the normal of the most violated constraint. The result is never NaN.

When no constraint is violated by u_nom the nominal row is returned untouched (bit-identical), so
plans that never come close behave exactly as without the filter.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import NamedTuple

import numpy as np

_FEAS_TOL = 1e-9  # relative slack when checking QP candidates (round-off of the exact intersections)


class SafetyResult(NamedTuple):
    acc: np.ndarray  # (N, 2) filtered accelerations
    changed: np.ndarray  # (N,) bool: row differs from the nominal
    h_min: np.ndarray  # (N,) smallest barrier value of the robot's rows (+inf: none in range, or a
    # quick bound showed every pair constraint slack, so they were not evaluated one by one)
    infeasible: np.ndarray  # (N,) bool: QP infeasible or inside the margin, fallback command used


@dataclass(frozen=True)
class SafetyFilter:
    """Per-robot CBF-QP on accelerations. None fields are filled in by `resolved` (Simulation does it)."""

    robot_radius: float | None = None  # m; None: the scenario's
    margin: float = 0.05  # m, keep centre distance ≥ 2·radius + margin (obstacles: radius + margin)
    a_max: float | None = None  # m/s², authority the filter may use; None: 0.9 · force_limit / mass
    gamma: float = 5.0  # barrier gain of ḣ ≥ −γ·h³ (units s/m²): larger acts later and harder
    sensing_range: float = 3.0  # m, centre distance (obstacles: surface distance) beyond which nothing counts

    def __post_init__(self):
        if self.robot_radius is not None and self.robot_radius <= 0:
            raise ValueError("SafetyFilter: robot_radius must be > 0")
        if self.a_max is not None and self.a_max <= 0:
            raise ValueError("SafetyFilter: a_max must be > 0")
        if self.margin < 0 or self.gamma <= 0 or self.sensing_range <= 0:
            raise ValueError("SafetyFilter: margin ≥ 0, gamma > 0 and sensing_range > 0 required")

    def resolved(self, robot_radius: float, mass: float = 10.0, force_limit: float = 80.0) -> SafetyFilter:
        """This filter with the unset fields taken from the robots and their controller."""
        return replace(
            self,
            robot_radius=self.robot_radius if self.robot_radius is not None else float(robot_radius),
            a_max=self.a_max if self.a_max is not None else 0.9 * float(force_limit) / float(mass),
        )

    def to_dict(self) -> dict:
        return {
            "robot_radius": self.robot_radius,
            "margin": self.margin,
            "a_max": self.a_max,
            "gamma": self.gamma,
            "sensing_range": self.sensing_range,
        }

    # ------------------------------------------------------------ filtering

    def filter(self, pos, vel, acc_nominal, obstacles=None, skip=None) -> tuple[np.ndarray, np.ndarray]:
        """(acc, changed_mask): the filtered (N, 2) accelerations and which rows differ from nominal."""
        res = self.solve(pos, vel, acc_nominal, obstacles, skip)
        return res.acc, res.changed

    def solve(self, pos, vel, acc_nominal, obstacles=None, skip=None) -> SafetyResult:
        """The filter with diagnostics. obstacles: an ObstacleField (or None); skip: indices of stopped
        robots (static obstacles to the others, their own command is left as is)."""
        if self.robot_radius is None or self.a_max is None:
            raise ValueError("SafetyFilter: call resolved(robot_radius, mass, force_limit) first")
        pos, vel = np.asarray(pos, float), np.asarray(vel, float)
        u_nom = np.asarray(acc_nominal, float)
        n = len(pos)
        skip_mask = np.zeros(n, bool)
        if skip:
            skip_mask[list(skip)] = True
        parts = [self._pair_rows(pos, vel, u_nom, skip_mask)]
        if obstacles is not None and len(obstacles):
            parts.append(self._obstacle_rows(pos, vel, u_nom, obstacles, skip_mask))
        h_min = parts[0].h_min if len(parts) == 1 else np.minimum(parts[0].h_min, parts[1].h_min)
        bad = parts[0].violated if len(parts) == 1 else parts[0].violated | parts[1].violated
        changed = np.zeros(n, bool)
        infeasible = np.zeros(n, bool)
        if not bad.any():  # the usual case: the nominal passes through untouched
            return SafetyResult(u_nom, changed, h_min, infeasible)
        acc = u_nom.copy()
        robots = np.flatnonzero(bad)
        rows = [[] for _ in robots]
        for p in parts:
            for k, row in p.gather(robots, self.a_max):
                rows[k].append(row)
        for k, i in enumerate(robots.tolist()):
            ux, uy, fallback = _solve_qp(rows[k], float(u_nom[i, 0]), float(u_nom[i, 1]), self.a_max)
            acc[i] = ux, uy
            infeasible[i] = fallback
            changed[i] = ux != u_nom[i, 0] or uy != u_nom[i, 1]
        return SafetyResult(acc, changed, h_min, infeasible)

    # ------------------------------------------------------------ constraint rows

    def _barrier(self, gap, rate, tang, alpha):
        """Barrier h and bound c of the whole constraint n·u ≥ c. Where gap ≤ 0 (h undefined, handled as
        contact) c is 0 and h is the signed extension rate − sqrt(2·α·(−gap)), for the diagnostics."""
        root = np.sqrt(2.0 * alpha * np.maximum(gap, 0.0))
        with np.errstate(divide="ignore", invalid="ignore"):
            h = root + rate
            c = -self.gamma * h**3 - alpha * rate / root - tang
        hard = gap <= 0
        if hard.any():
            c = np.where(hard, 0.0, c)
            h = np.where(hard, rate - np.sqrt(2.0 * alpha * np.maximum(-gap, 0.0)), h)
        return h, c, hard

    def _pair_rows(self, pos, vel, u, skip) -> _Rows:
        """Every ordered pair (i, j) at once as (N, N) arrays: row (i, j) is robot i's half-constraint
        against j, normal (p_i − p_j)/d. Complex numbers keep the 2D algebra to a few array ops."""
        z = _complex(pos)
        dz = z[:, None] - z[None, :]
        d = np.abs(dz)
        np.fill_diagonal(d, np.inf)
        d_min = float(d.min())
        if d_min >= self.sensing_range:
            return _Rows.none(len(pos))
        w, uz = _complex(vel), _complex(u)
        any_skip = bool(skip.any())
        if self._all_slack(d_min, w, uz, any_skip):  # the usual case when nobody is close
            return _Rows.none(len(pos))
        far = d >= self.sensing_range
        if any_skip:  # a stopped robot gets no rows of its own; it is the others' static obstacle
            far[skip] = True
        inv = 1.0 / np.maximum(d, 1e-12)  # coincident centres: normal 0 here, set in rows()
        dot_cross = dz.conj() * (w[:, None] - w[None, :])  # Δp·Δv + i·(Δp × Δv)
        rate = dot_cross.real * inv
        tang = (dot_cross.imag * inv) ** 2 * inv  # (‖Δv‖² − ḋ²)/d
        if any_skip:  # j stopped: i takes the whole constraint, braking alone
            one_side = np.broadcast_to(skip[None, :], d.shape)
            alpha = np.where(one_side, self.a_max, 2.0 * self.a_max)
        else:
            one_side, alpha = False, 2.0 * self.a_max
        h, c, hard = self._barrier(d - (2.0 * self.robot_radius + self.margin), rate, tang, alpha)
        bound = np.where(far, -np.inf, np.where(one_side, c, 0.5 * c))
        hard &= ~far
        violated = hard | ((dz.conj() * uz[:, None]).real * inv < bound)
        h = np.where(far, np.inf, h)
        return _Rows(violated.any(axis=1), h.min(axis=1), ~far, dz * inv, bound, hard, h, pair=True)

    def _all_slack(self, d_min: float, w, uz, one_sided: bool) -> bool:
        """Cheap sufficient test that no pair row can be violated, from the closest pair distance, the
        fastest robot and the largest command alone: with |ḋ| ≤ ‖Δv‖ ≤ 2·v_max, tang ≥ 0 and
        root ≥ root_min, every bound c ≤ −γ·(root_min − 2v)³ + 2·α·v/root_min, and n·u ≥ −max‖u‖
        (shared rows need c/2 ≤ −max‖u‖, rows against a stopped robot c ≤ −max‖u‖ with α = a_max)."""
        gap = d_min - (2.0 * self.robot_radius + self.margin)
        if not gap > 0:
            return False
        v2, u_max = 2.0 * float(np.abs(w).max()), float(np.abs(uz).max())
        cases = ((2.0 * self.a_max, 2.0 * u_max),) + (((self.a_max, u_max),) if one_sided else ())
        for alpha, need in cases:
            root = math.sqrt(2.0 * alpha * gap)
            if root <= v2 or -self.gamma * (root - v2) ** 3 + alpha * v2 / root >= -need:
                return False
        return True

    def _obstacle_rows(self, pos, vel, u, field, skip) -> _Rows:
        dist, grad = field.distances_and_normals(pos)  # (N, M), (N, M, 2)
        far = (dist >= self.sensing_range) | skip[:, None]
        if far.all():
            return _Rows.none(len(pos))
        rate = np.einsum("nmd,nd->nm", grad, vel)
        h, c, hard = self._barrier(dist - self.robot_radius - self.margin, rate, 0.0, self.a_max)
        bound = np.where(far, -np.inf, c)
        hard &= ~far
        violated = hard | (np.einsum("nmd,nd->nm", grad, u) < bound)
        h = np.where(far, np.inf, h)
        return _Rows(violated.any(axis=1), h.min(axis=1), ~far, grad, bound, hard, h, pair=False)


def _complex(a: np.ndarray) -> np.ndarray:
    """(N, 2) float → (N,) complex x + iy (a view when the rows are contiguous)."""
    if a.dtype != np.float64 or not a.flags.c_contiguous:
        a = np.ascontiguousarray(a, dtype=np.float64)
    return a.view(np.complex128)[:, 0]


@dataclass
class _Rows:
    """One family of constraints (robot pairs or obstacles) of all robots, as (N, M) arrays."""

    violated: np.ndarray  # (N,) some row of the robot is violated by its nominal command
    h_min: np.ndarray  # (N,)
    near: np.ndarray | None  # (N, M) the row exists (in range, not stopped)
    normal: np.ndarray | None  # (N, M) complex (pairs) or (N, M, 2) (obstacles), unit
    bound: np.ndarray | None
    hard: np.ndarray | None
    h: np.ndarray | None
    pair: bool = False

    @classmethod
    def none(cls, n: int) -> _Rows:
        return cls(np.zeros(n, bool), np.full(n, np.inf), None, None, None, None, None)

    def gather(self, robots: np.ndarray, r: float):
        """(k, (a_x, a_y, b, contact, h)) for the rows of robots[k] that can bind on the disc ‖u‖ ≤ r
        (rows with b ≤ −r hold everywhere on it), as Python floats for the small per-robot QP."""
        if self.near is None:
            return []
        sel = self.near[robots] & ((self.bound[robots] > -r) | self.hard[robots])
        k, col = np.nonzero(sel)
        rob = robots[k]
        if self.pair:
            nz = self.normal[rob, col]
            ax, ay = nz.real, nz.imag
            zero = np.abs(nz) < 0.5  # coincident centres: split along ±x by index
            if zero.any():
                ax = np.where(zero, np.where(col > rob, 1.0, -1.0), ax)
        else:
            g = self.normal[rob, col]
            ax, ay = g[:, 0], g[:, 1]
        fields = (ax, ay, self.bound[rob, col], self.hard[rob, col], self.h[rob, col])
        return zip(k.tolist(), zip(*(f.tolist() for f in fields)))


def _solve_qp(rows, ux, uy, r) -> tuple[float, float, bool]:
    """argmin ‖u − u0‖ s.t. a·u ≥ b for each row (a_x, a_y, b, contact, h) (unit a), ‖u‖ ≤ r;
    returns (u_x, u_y, fallback_used). Plain floats: a robot has a handful of rows, numpy would
    spend more on call overhead than on arithmetic.

    Exact in 2D: the projection of an infeasible u0 onto the convex feasible set lies on its boundary,
    so it is one of: the projection onto the disc, onto one line, a line–line or a line–circle
    intersection. Candidates are tried nearest first; the first feasible one is the answer.
    """
    contact = [row for row in rows if row[3]]
    if contact:  # inside the margin: maximal separation along the worst such normal (lowest h)
        ax, ay = min(contact, key=lambda row: row[4])[:2]
        return r * ax, r * ay, True
    norm = math.hypot(ux, uy)
    s = r / norm if norm > r else 1.0
    cands = [(ux * s, uy * s)]
    for ax, ay, b, _, _ in rows:
        e = b - (ax * ux + ay * uy)
        cands.append((ux + e * ax, uy + e * ay))
        if abs(b) <= r:  # the line meets the circle: foot b·a plus/minus along the line
            t = math.sqrt(r * r - b * b)
            cands += [(b * ax - t * ay, b * ay + t * ax), (b * ax + t * ay, b * ay - t * ax)]
    for k in range(len(rows)):
        ax, ay, b = rows[k][:3]
        for m in range(k + 1, len(rows)):
            cx, cy, c = rows[m][:3]
            det = ax * cy - ay * cx
            if abs(det) > 1e-12:  # parallel lines meet nowhere
                cands.append(((b * cy - c * ay) / det, (ax * c - cx * b) / det))
    tol = _FEAS_TOL * (1.0 + r + max((abs(row[2]) for row in rows), default=0.0))
    r_tol = (r + tol) ** 2
    for x, y in sorted(cands, key=lambda p: (p[0] - ux) ** 2 + (p[1] - uy) ** 2):
        if x * x + y * y <= r_tol and all(ax * x + ay * y >= b - tol for ax, ay, b, _, _ in rows):
            n = math.hypot(x, y)
            return (x * r / n, y * r / n, False) if n > r else (x, y, False)
    # infeasible: brake as hard as possible against the most violated row
    ax, ay = max(rows, key=lambda row: row[2] - (row[0] * ux + row[1] * uy))[:2]
    return r * ax, r * ay, True


def pair_avoidable(r: np.ndarray, w: np.ndarray, accel: float, contact_m: float, horizon_s: float = 2.0):
    """Could two discs at relative position r (m) and velocity w (m/s) avoid touching (centre distance
    < contact_m) if both used `accel` m/s² from now on? Tries the two natural strategies, with relative
    acceleration 2·accel: cancel the relative velocity (brake along −w), or separate along r; True if
    either keeps them apart. True proves the pair can stay apart; False only that neither strategy does
    (used by scripts/closed_loop/disturbance_bench.py to check that a scripted push could be survived at all)."""
    t = np.linspace(0.0, horizon_s, 401)[:, None]
    speed, gap = np.linalg.norm(w), np.linalg.norm(r)
    strategies = []
    if speed > 1e-9:  # brake the relative motion to rest, then stay
        strategies.append((-2.0 * accel * w / speed, speed / (2.0 * accel)))
    if gap > 1e-9:  # push apart along the line of centres for the whole horizon
        strategies.append((2.0 * accel * r / gap, horizon_s))
    for u, stop in strategies:
        tt = np.minimum(t, stop)
        path = r + w * tt + 0.5 * u * tt**2
        if np.linalg.norm(path, axis=1).min() >= contact_m:
            return True
    return speed < 1e-9 and gap >= contact_m
