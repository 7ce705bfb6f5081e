"""Team timing (`--timing team`): one phase for the whole team, rest to rest, v/a/j limits in the 2D norm.

Design (chosen because per-robot or per-waypoint ruckig goes badly wrong — late, loops, 0.5 m errors —
and ruckig 0.19 community has no intermediate waypoints):

1. Each robot's waypoints become a quintic B-spline p_i(τ) on the plan's own clock τ ∈ [0, T_plan]
   (knots at the waypoints; C⁴, so jerk is continuous). By default it is jerk-penalised: λ∫|p'''|²
   traded against waypoint error, λ as large as keeps every waypoint within `waypoint_tolerance`
   (1.5 cm), start and goal exact. Jittery plans (diffusion samples) would otherwise have a huge
   |p'''| and be slowed down a lot (5 mm noise: stretch 3.6 → 1.05); straight or constant-acceleration
   paths come out unchanged. A hand-over from motion uses the exact interpolant instead. Plans
   coarser than 0.1 s get extra knots on their polyline first, so the spline cannot swing wide.
2. ONE shared phase τ(t) for the whole team is driven by ruckig in 1D, from τ = 0, τ̇ = τ̇0 to
   τ = T_plan, τ̇ = 0, τ̈ = 0. Every robot sits at p_i(τ(t)), so all follow their planned paths on one
   clock: if one robot is too fast for the limits, the whole team slows down together and the plan's
   inter-robot timing (hence its clearance) survives.
3. Chain rule: ṗ = p'τ̇, p̈ = p''τ̇² + p'τ̈, p⃛ = p'''τ̇³ + 3p''τ̇τ̈ + p'τ⃛. With V, A, J the largest
   |p'|, |p''|, |p'''| over all robots (2D norms), ruckig's phase limits are chosen so the triangle
   inequality bounds the 2D norms:  cruise τ̇max = min(1, v/V, √(½a/A), ∛(½j/J)); then τ̈max takes the
   acceleration budget left at cruise, τ⃛max the jerk budget left (the cross term 3Aτ̇τ̈ gets at most
   half of it). Straight constant-speed plans (A = J = 0) get the exact limits v/V, a/V, j/V.
   The limits are then verified on the samples (finite differences for jerk) and all shrunk and
   re-solved if violated. stretch = 1/τ̇max ≥ 1 (the plan is never sped up).

4. One cruise rate for the whole plan lets one sharp corner slow everything (a 90° corner at 0.1 s
   waypoints: stretch ≈ 3.4), so the phase is also timed in 12 equal stretches of plan time, each with its
   own rate and limits from its own derivative bounds, joined state to state (ruckig, τ̈ = 0 at the
   joints) with boundary rates capped by what the neighbours can brake or speed up to. Still one phase for
   the whole team. Whichever of the two is faster (and within the limits on the samples) is used; on
   diffusion plans the stretched one is 10–40 % shorter. `stretch` is then the slowest stretch's factor.
5. From rest, unless a segment count is given, more candidates: 12, 48 and 192 stretches (each joint costs
   a jerk ramp, so short dense plans keep 12; on long crowd plans a twelfth always holds some robot's
   corner, and finer stretches let the team cruise between corners), each also with 0.8 instead of ½ of
   the acceleration for the cruise in curves (faster through them, slower to change rate). The fastest
   proven samples win; the candidates are sampled in the order of their unshrunk durations, a bound.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.interpolate import BSpline

from simplan.plan import Plan
from simplan.scenario import Limits
from simplan.smoothing import densify, fit_spline
from simplan.timing.phase import (
    PhaseTable,
    derivatives,
    edge_rates,
    max_norm2d,
    norm2d,
    phase_limits,
    top_threshold,
    worst_ratio,
    worst_ratio_of_tops,
)
from simplan.timing.reference import Reference

_MAX_KNOT_DT = 0.1  # s of plan time between spline knots at most (plans are 0.1 s by default)
# The phases tried from rest when no segment count is given (team_phase): SEGMENTS equal stretches, and
# SEGMENT_GROWTH× as many, twice (never more stretches than knot intervals), each at every ACC_SHARES
# (phase_limits' share of the acceleration for the cruise in curves). Measured (docs/makespan.md,
# *Ninth session, team clock*): short dense plans are fastest with 12 (every joint costs a jerk ramp),
# the long crowd plans with 100-200 (one slow robot no longer sets the rate of a twelfth of the plan).
SEGMENTS = 12
SEGMENT_GROWTH = 4
SEGMENT_CHOICES = 3
ACC_SHARES = (0.5, 0.8)


def team_spline(plan: Plan, waypoint_tolerance: float = 0.015):
    """The team's smoothed quintic on the plan clock (coarse plans densified first) and its knot times."""
    # Coarse plans are the polyline through their waypoints: add points on it (≤ 0.1 s apart), so the
    # spline follows the segments instead of swinging wide between few knots.
    sub = max(1, math.ceil(plan.dt / _MAX_KNOT_DT - 1e-9))
    positions = densify(plan.positions, sub)
    tau = np.arange(positions.shape[1]) * (plan.dt / sub)
    return positions, tau, fit_spline(positions, tau, waypoint_tolerance)


def time_team(
    plan: Plan,
    limits: Limits,
    control_dt: float = 0.01,
    initial_velocity: np.ndarray | None = None,
    waypoint_tolerance: float = 0.015,
    segments: int | None = None,
) -> Reference:
    """Turn a Plan into a Reference at `control_dt` that starts (and ends) at rest, within `limits`
    (see team_phase)."""
    return team_phase(plan, limits, control_dt, initial_velocity, waypoint_tolerance, segments).ref


@dataclass
class TeamPhase:
    """The team timing and what it was made of (the per-robot release timing continues from it)."""

    ref: Reference
    spline: BSpline  # the team spline the phase drives (the clamped one after a hand-over)
    table: PhaseTable  # the phase τ(t)
    edges: np.ndarray  # (K+1,) plan times of the phase's piece joints (τ̈ = 0 there)
    marks: list  # (rows of table, time) at each edge: where the phase is at that joint


def team_phase(
    plan: Plan,
    limits: Limits,
    control_dt: float = 0.01,
    initial_velocity: np.ndarray | None = None,
    waypoint_tolerance: float = 0.015,
    segments: int | None = None,
    fitted=None,
    deviation=None,
) -> TeamPhase:
    """The team timing (time_team's Reference) with its phase; `fitted` = team_spline(plan) if known,
    `deviation()` = path_deviation of that spline if known.

    initial_velocity (N, 2): the robots' current velocities, so a closed loop hands over without
    stopping: the phase starts moving (see below). Default: at rest.
    waypoint_tolerance: how far a smoothing spline may pass from a waypoint (0 → always interpolate).
    segments: the phase may cruise at a different rate in each of this many equal stretches of plan
    time (1 → one rate for the whole plan); the faster of the two timings is kept. None (the default):
    from rest, the fastest of the phases of SEGMENT_CHOICES stretch counts (SEGMENTS, ×SEGMENT_GROWTH, …)
    and one rate, each at every ACC_SHARES; with a hand-over, SEGMENTS as with an int.
    """
    search = segments is None
    segments = SEGMENTS if segments is None else segments
    positions, tau, spline = fitted or team_spline(plan, waypoint_tolerance)
    fitted_spline = spline
    n = positions.shape[0]
    t_plan = float(tau[-1])
    v0 = None if initial_velocity is None else np.asarray(initial_velocity, float).reshape(n, 2)
    if v0 is not None and not np.any(v0):
        v0 = None

    edges = np.linspace(0.0, t_plan, max(segments, 1) + 1)
    norms = DerivativeNorms(spline, tau, edges)
    one = _limits_on(norms, tau[0], tau[-1], limits)
    rate0 = 0.0
    if v0 is not None:
        # Hand-over: the phase starts at the rate that best explains v0 along the planned directions;
        # an interpolant that starts exactly along v0 is used when it costs little speed, else the
        # controller absorbs the (small) velocity mismatch.
        d1 = spline.derivative(1)(0.0).reshape(n, 2)
        rate0 = float(np.clip((d1 * v0).sum() / max((d1 * d1).sum(), 1e-12), 0.0, one[0]))
        if rate0 > 1e-3:
            clamped = fit_spline(positions, tau, 0.0, start_derivative=v0 / rate0)
            norms_c = DerivativeNorms(clamped, tau, edges)
            limits_c = _limits_on(norms_c, tau[0], tau[-1], limits)
            if limits_c[0] >= 0.9 * one[0]:
                spline, one, norms = clamped, limits_c, norms_c
                rate0 = min(rate0, one[0])

    if search and rate0 == 0.0 and t_plan > 0:  # from rest: the stretch counts up to the knot intervals
        counts = [SEGMENTS * SEGMENT_GROWTH**k for k in range(SEGMENT_CHOICES)]
        counts, shares = [c for c in counts if c <= max(len(tau) - 1, 1)], ACC_SHARES
    else:  # a given count (or a hand-over): that count and one rate, at share ½
        counts, shares = [segments], (0.5,)
    candidates = _candidates(norms, t_plan, counts, shares, limits)
    best, best_edges = _fastest_phase(spline, candidates, rate0, control_dt, limits)
    _, samples, stretch, table, marks = best
    dev = deviation() if deviation and spline is fitted_spline else path_deviation(spline, plan.positions)
    ref = Reference.sampled(*samples.reference_arrays(), control_dt, "team", dev, stretch)
    return TeamPhase(ref, spline, table, best_edges, marks)


def _candidates(norms, t_plan: float, counts, shares, limits: Limits) -> list:
    """(edges, limits per stretch) of the phases team_phase tries, in order of preference on a tie (the
    fixed timing's two first): per share, one rate, then each count of equal stretches (none when the
    plan has no length). Stretch bounds are read off the norms' grid (40 points a knot interval, plus SEGMENTS' edges): an
    edge of a finer count between two grid points is not itself evaluated, which the samples' check
    covers."""
    whole = np.array([0.0, t_plan])
    out = []
    for share in shares:
        out.append((whole, [_limits_on(norms, 0.0, t_plan, limits, share)]))
        for count in counts if t_plan > 0 else ():
            if count > 1:
                e = np.linspace(0.0, t_plan, count + 1)
                out.append((e, [_limits_of(b, limits, share) for b in norms.stretch_bounds(e)]))
    return out


def _fastest_phase(spline, candidates, rate0: float, dt: float, limits: Limits):
    """(the sampled phase, its edges): the candidate (edges, limits) whose samples end first (ties: the
    earlier candidate). Raises RuntimeError when none can be timed.

    A phase is only sampled (the costly part) where it could be the fastest: shrinking its limits only
    lengthens it, so its unshrunk duration bounds what its samples give, and candidates are sampled in
    the order of that bound until even the next bound cannot beat the best sampled end. For one rate that
    holds as shrinking is a time dilation (rates × s, accelerations × s², jerks × s³) up to the hand-over
    rate, which is not scaled; for several stretches only from rest (rate0 = 0, an exact dilation): in a
    hand-over they are sampled whatever their bound."""
    bounds = []
    for e, lims in candidates:
        bound = _time_pieces(spline, e, lims, rate0, dt, limits, sample=False)
        bounds.append(-math.inf if bound is not None and rate0 != 0.0 and len(lims) > 1 else bound)
    best = None  # (end, candidate index, the sampled phase)
    for bound, k in sorted((b, k) for k, b in enumerate(bounds) if b is not None):
        if best is not None and best[:2] < (bound, k):  # not even its bound beats the best (ties: by k)
            break
        got = _time_pieces(spline, candidates[k][0], candidates[k][1], rate0, dt, limits)
        if got is not None and (best is None or (got[0][-1], k) < best[:2]):
            best = (got[0][-1], k, got)
    if best is None:
        raise RuntimeError("ruckig failed to time the team phase")
    return best[2], candidates[best[1]][0]


class DerivativeNorms:
    """The largest 2D norm over all robots of the spline's first three derivatives, on a dense τ grid
    (40 points per knot interval, plus the stretch edges): bounds over any stretch are then a max over
    its grid points.

    Evaluated once, kept as each grid point's largest x² + y² over the robots; a stretch's bound is
    the largest hypot of the values whose x² + y² comes near the stretch's largest (phase.max_norm2d's
    rule), re-evaluated at those few grid points: the very float of the largest hypot over every
    robot and grid point of the stretch, without a hypot per value (robots at one speed tie at every
    grid point, hardly ever over a stretch)."""

    def __init__(self, spline: BSpline, tau: np.ndarray, edges: np.ndarray = ()):
        grid = np.linspace(tau[0], tau[-1], 40 * (len(tau) - 1) + 1)
        self.grid = np.unique(np.r_[grid, np.clip(edges, tau[0], tau[-1])])
        self.n = spline.c.shape[1] // 2
        self.ders = derivatives(spline)
        # grid points per evaluation: arrays that stay in cache (measured on the shared machine, 100
        # robots: 0.25 MB chunks 18 % faster than 2 MB)
        chunk = max(64, 16_384 // self.n)
        self.sq = []  # per derivative: (G,) the largest x² + y² over the robots at each grid point
        for der in self.ders:
            out = np.empty(len(self.grid))
            for k in range(0, len(self.grid), chunk):
                v = der(self.grid[k : k + chunk])
                with np.errstate(over="ignore", invalid="ignore"):  # (overflow: the plain way, below)
                    out[k : k + chunk] = (v[:, 0::2] * v[:, 0::2] + v[:, 1::2] * v[:, 1::2]).max(axis=1)
            self.sq.append(out)
        self._memo: dict = {}

    def bounds(self, a: float, b: float) -> tuple[float, float, float]:
        lo, hi = (int(x) for x in np.searchsorted(self.grid, [a - 1e-9, b + 1e-9]))
        if (lo, hi) not in self._memo:
            self._memo[lo, hi] = tuple(self._largest(o, lo, hi) for o in range(3))
        return self._memo[lo, hi]

    def prefetch(self, edges: np.ndarray) -> None:
        """bounds(a, b) of every stretch between consecutive edges, made at once: each derivative is
        evaluated once at every stretch's candidate grid points (_largest's), not once a stretch (a
        192-stretch phase: 576 spline calls). The same floats: a spline's value at a point does not
        depend on the other points it is evaluated with, and each stretch's largest is taken over its
        own values as in _largest (phase.max_norm2d's rule; tests/test_timing_speed.py compares)."""
        lo, hi = self._indices(edges)
        if len(lo) == 0 or np.any(hi <= lo):
            return  # (an empty stretch: bounds() raises for it as before)
        new = np.array([k not in self._memo for k in zip(lo.tolist(), hi.tolist())], bool)
        lo, hi = lo[new], hi[new]  # (stretches made before, e.g. at the other share, are not made again)
        if len(lo) == 0:
            return
        counts = hi - lo
        owner = np.repeat(np.arange(len(lo)), counts)  # every stretch's grid indices, one after another
        idx = np.arange(len(owner)) - np.repeat(np.cumsum(counts) - counts, counts) + lo[owner]
        starts = np.cumsum(counts) - counts
        found = []
        for order in range(3):
            sq = self.sq[order][idx]
            top = np.maximum.reduceat(sq, starts)
            if not np.isfinite(top).all():  # NaN or overflow somewhere: _largest's plain way, one by one
                found.append([self._largest(order, int(a), int(b)) for a, b in zip(lo, hi)])
                continue
            pick = sq >= top_threshold(top)[owner]
            at, who = idx[pick], owner[pick]
            v = self.ders[order](self.grid[at]).reshape(len(at), self.n, 2)
            x, y = v[..., 0], v[..., 1]
            with np.errstate(over="ignore", invalid="ignore"):
                vsq = (x * x + y * y).max(axis=1)
            first = np.r_[0, np.flatnonzero(who[1:] != who[:-1]) + 1]  # (every stretch picks ≥ 1 point)
            vtop = np.maximum.reduceat(vsq, first)
            if not np.isfinite(vtop).all():
                found.append([self._largest(order, int(a), int(b)) for a, b in zip(lo, hi)])
                continue
            near = (x * x + y * y) >= top_threshold(vtop)[who][:, None]
            norms = np.where(near, np.hypot(x, y), -np.inf)
            found.append(np.maximum.reduceat(norms.max(axis=1), first).tolist())
        for k, key in enumerate(zip(lo.tolist(), hi.tolist())):
            self._memo.setdefault(key, (found[0][k], found[1][k], found[2][k]))

    def stretch_bounds(self, edges: np.ndarray) -> list:
        """[bounds(a, b) for each stretch between consecutive edges], made at once (prefetch) and read
        off the memo by the grid indices (bounds' own, found for every edge at once)."""
        self.prefetch(edges)
        lo, hi = self._indices(edges)
        memo = self._memo
        return [memo[k] if k in memo else self.bounds(a, b) for k, a, b in zip(zip(lo.tolist(), hi.tolist()), edges[:-1], edges[1:])]

    def _indices(self, edges: np.ndarray):
        """(lo, hi) grid indices of every stretch between consecutive edges, as bounds() finds them."""
        lo = np.searchsorted(self.grid, np.asarray(edges[:-1], float) - 1e-9)
        hi = np.searchsorted(self.grid, np.asarray(edges[1:], float) + 1e-9)
        return lo, hi

    def _largest(self, order: int, lo: int, hi: int) -> float:
        sq = self.sq[order][lo:hi]
        top = sq.max()
        if not np.isfinite(top):  # NaN or overflow: every value of the stretch, the plain way
            at = self.grid[lo:hi]
        else:
            at = self.grid[lo:hi][sq >= top_threshold(top)]
        return float(max_norm2d(self.ders[order](at).reshape(len(at), self.n, 2)))


def _limits_on(norms: DerivativeNorms, a: float, b: float, limits: Limits, share: float = 0.5):
    """Phase limits on the plan clock over [a, b]: never faster than the plan (rate at most 1)."""
    return _limits_of(norms.bounds(a, b), limits, share)


def _limits_of(bounds, limits: Limits, share: float):
    """_limits_on's phase limits from a stretch's derivative bounds."""
    return phase_limits(bounds, limits.v_max, limits.a_max, limits.j_max, 1.0, share)


def _time_pieces(spline, edges, local, rate0, dt, limits: Limits, sample: bool = True):
    """The phase from edges[0] to edges[-1], one ruckig piece per stretch with its own cruise rate and
    limits, joined state to state (τ̈ = 0 at the joints; one stretch = one rate for the whole plan).

    Boundary rates are capped by what the neighbouring stretch can brake or speed up to. Still one team
    phase: every robot stays on its planned path on the same clock. All limits are shrunk and re-solved
    while the samples violate them. None when it cannot satisfy the limits. sample=False: only the
    last sample time of the unshrunk phase (a lower bound of what sampling it would give).
    """
    lengths = np.diff(edges)
    scale = 1.0
    for _attempt in range(12):
        lims = [(r * scale, ac * scale**2, j * scale**3) for r, ac, j in local]
        caps = [min(rate0, lims[0][0])] + [min(a[0], b[0]) for a, b in zip(lims[:-1], lims[1:])] + [0.0]
        v = edge_rates(np.array(caps), lengths, *np.array([lim[1:] for lim in lims]).T)
        table, marks = PhaseTable(), [(0, 0.0)]
        try:
            for k, lim in enumerate(lims):
                table.add_solved(edges[k], edges[k + 1], v[k], v[k + 1], *lim)
                marks.append((table.n_rows, table.duration))
        except RuntimeError:
            return None
        if not sample:
            return int(np.ceil(table.duration / dt - 1e-9)) * dt  # = PhaseSamples' t[-1]
        samples = PhaseSamples(spline, table, float(edges[-1]), dt)
        worst = samples.worst_ratio(limits)
        if worst <= 1.0:
            slowest = min(r for r, _, _ in lims)
            return samples.t, samples, 1.0 / slowest if slowest < 1.0 - 1e-9 else 1.0, table, marks
        # Shrink everything; the kinematic terms scale like τ̇, τ̇², τ̇³ so a cube root suffices.
        scale *= worst ** (-1.0 / 3.0) * 0.98
    return None


# Floats of (samples × 2N) per block of PhaseSamples: each block's velocity, acceleration and their
# largest norms made while its temporaries stay in cache (one pass over (S, 2N) arrays of tens of MB
# per candidate was mostly page faults and memory traffic on the crowd plans).
_BLOCK_VALUES = 65_536


class PhaseSamples:
    """A phase sampled at `dt`: velocities and accelerations of every robot time-major ((S, N, 2), as
    the spline gives them) in blocks of samples, with the largest norms of velocity, acceleration and
    acceleration step over all of them (all the limit check needs); positions and the robot-major
    (N, S, 2) arrays of a Reference only for the phase that is kept (reference_arrays).

    The same floats as one pass: a spline's value at a point does not depend on the other points, the
    products are element by element, a step across two blocks is the same difference, and each
    block's largest norm is its exact largest hypot (phase.max_norm2d), so their largest is the
    whole's (NaN kept: it propagates through both maxima)."""

    def __init__(self, spline: BSpline, table: PhaseTable, end: float, dt: float):
        steps = int(np.ceil(table.duration / dt - 1e-9)) + 1
        self.t, self.dt = np.arange(steps) * dt, dt
        s = table.sample(self.t, end)
        self.spline, self.n = spline, spline.c.shape[1] // 2
        # Past the end of its domain (a fast hand-over that overshoots) the spline extrapolates smoothly.
        self.tau, rate, acc = s[:, 0], s[:, 1:2], s[:, 2:3]
        d1, d2 = derivatives(spline, 2)
        size = max(16, _BLOCK_VALUES // (2 * self.n))
        self.blocks = []  # (first sample, vel (c, N, 2), accel (c, N, 2))
        tops = ([], [], [])  # per block: the largest |v|, |a| and |Δa| (steps within the block and into it)
        last = None
        for lo in range(0, steps, size):
            hi = min(steps, lo + size)
            e1, e2 = d1(self.tau[lo:hi]), d2(self.tau[lo:hi])
            r, ra = rate[lo:hi], acc[lo:hi]
            vel, accel = e1 * r, e2 * r**2 + e1 * ra
            if hi == steps:  # The last sample is the goal at rest exactly (ruckig lands there up to float noise).
                vel[-1], accel[-1] = 0.0, 0.0
            vel, accel = vel.reshape(hi - lo, self.n, 2), accel.reshape(hi - lo, self.n, 2)
            self.blocks.append((lo, vel, accel))
            tops[0].append(max_norm2d(vel))
            tops[1].append(max_norm2d(accel))
            if hi - lo > 1:
                tops[2].append(max_norm2d(accel[1:] - accel[:-1]))
            if last is not None:
                tops[2].append(max_norm2d(accel[:1] - last))
            last = accel[-1:]
        self.tops = [np.max(x) if x else None for x in tops]

    def worst_ratio(self, limits: Limits) -> float:
        """phase.worst_ratio(vel, accel, dt, v_max, a_max, j_max, time_axis=0) of all the samples."""
        lim = [float(x) for x in (limits.v_max, limits.a_max, limits.j_max)]
        if min(lim) <= 0 or any(math.isnan(x) for x in lim):  # (not the team's limits: the plain way)
            vel, accel = (np.concatenate([b[k] for b in self.blocks]) for k in (1, 2))
            return worst_ratio(vel, accel, self.dt, *lim, time_axis=0)
        return worst_ratio_of_tops(self.tops, self.dt, *(np.float64(x) for x in lim))

    def reference_arrays(self):
        """(t, positions, velocities, accelerations), the last three (N, S, 2)."""
        steps = len(self.t)
        out = [np.empty((self.n, steps, 2)) for _ in range(3)]
        # each (x, y) pair moved as one 16-byte item (a complex view: the same bytes), so the transpose
        # copies rows of items, not numpy's inner loops of two floats (3× faster)
        pos, vel, acc = (x.view(np.complex128)[..., 0] for x in out)
        for lo, v, a in self.blocks:
            hi = lo + len(v)
            p = np.ascontiguousarray(self.spline(self.tau[lo:hi])).reshape(hi - lo, self.n, 2)
            for dst, src in ((pos, p), (vel, v), (acc, a)):
                dst[:, lo:hi] = src.view(np.complex128)[..., 0].T
        return (self.t, *out)


# path_deviation's spline samples (robots × samples) evaluated at once: its arrays are a few of these
# (× 16 bytes) each. A plan at the size limit (256 robots × 19 531 waypoints, 40 M samples) had them
# take 5 GB in one pass (docs/qa.md, fifteenth session).
_DEVIATION_POINTS = 1 << 20


def path_deviation(spline: BSpline, plan_positions: np.ndarray, per_segment: int = 8) -> float:
    """Largest distance from the reference path (the spline) to the robot's planned polyline.

    A point of the spline between waypoints k and k+1 is compared with the polyline segments k-2..k+2
    (its own stretch of the plan), which keeps this linear in the plan length. Evaluated a block of plan
    segments at a time (_DEVIATION_POINTS): the largest of the blocks' largest is the same float.
    """
    n, horizon, _ = plan_positions.shape
    if horizon < 2:
        return 0.0
    tau = np.linspace(0.0, spline.t[-1], per_segment * (horizon - 1) + 1)
    plan_t = plan_positions.transpose(1, 0, 2)  # (T, N, 2)
    rows = max(1, _DEVIATION_POINTS // (per_segment * n))
    # (np.max: a NaN block's NaN carries through, as in one pass)
    blocks = [_rows_deviation(spline, tau, plan_t, per_segment, a, min(a + rows, horizon - 1))
              for a in range(0, horizon - 1, rows)]  # fmt: skip
    return float(np.max(blocks))


def _rows_deviation(spline, tau, plan_t, per_segment: int, a: int, b: int) -> float:
    """path_deviation over the spline's samples in plan segments a..b−1 (and the goal when b is the last)."""
    horizon, n = plan_t.shape[:2]
    last = b == horizon - 1
    pts = spline(tau[a * per_segment : b * per_segment + (1 if last else 0)]).reshape(-1, n, 2)  # (G, N, 2)
    # Samples grouped by the plan segment they fall in (per_segment each; the last sample, the goal,
    # goes with the last segment), so each window offset is one (rows, N) array of segments broadcast
    # over its samples instead of a gather per sample.
    body = pts[: (b - a) * per_segment].reshape(b - a, per_segment, n, 2)
    index = np.arange(a, b)  # each row's segment
    valid = np.ones(body.shape[:3], bool)
    if last:  # an extra row holds the goal sample (padded), on the last segment
        seg = np.concatenate([body, np.zeros((1, per_segment, n, 2))])
        seg[-1, 0] = pts[-1]
        index = np.r_[index, horizon - 2]
        valid = np.concatenate([valid, np.zeros((1, per_segment, n), bool)])
        valid[-1, 0] = True
    else:
        seg = body
    # The largest over samples of the smallest distance over the window: first as sums of squares
    # (cheap), then the hypot distances of the samples whose sum comes near the largest (about one),
    # the same float as taking every hypot (see phase.max_norm2d). The window's minimum is at most the
    # distance to the sample's own segment (offset 0), so only samples whose own-segment sum comes near
    # the largest window minimum of a few (those with the largest own-segment sums) can hold the top:
    # the other window offsets are looked at for those alone.
    own = _segment_offset(seg, plan_t[index][:, None], (plan_t[index + 1] - plan_t[index])[:, None])
    sq0 = own[..., 0] * own[..., 0] + own[..., 1] * own[..., 1]

    def window_sq(entries):  # the window minimum of the sums of squares at (row, sample, robot) entries
        row, sample, robot = entries
        out = np.full(len(row), np.inf)
        for offset in range(-2, 3):
            k = np.clip(index[row] + offset, 0, horizon - 2)
            off = _segment_offset(seg[row, sample, robot], plan_t[k, robot], plan_t[k + 1, robot] - plan_t[k, robot])
            np.minimum(out, off[..., 0] * off[..., 0] + off[..., 1] * off[..., 1], out=out)
        return out

    if np.isfinite(sq0[valid]).all():  # (NaN or inf: every sample, the plain way below)
        flat = np.flatnonzero(valid)
        few = flat[np.argpartition(sq0.ravel()[flat], -min(32, len(flat)))[-32:]]
        low = window_sq(np.unravel_index(few, sq0.shape)).max()  # ≤ the top: a max over some samples
        cand = np.nonzero(valid & (sq0 >= top_threshold(np.array(low))))
        sq = window_sq(cand)
        top = sq.max()
        keep = sq >= top_threshold(np.array(top))
        row, sample, robot = (x[keep] for x in cand)
    else:
        sq = np.full(seg.shape[:3], np.inf)
        for offset in range(-2, 3):  # one window offset at a time
            k = np.clip(index + offset, 0, horizon - 2)
            off = _segment_offset(seg, plan_t[k][:, None], (plan_t[k + 1] - plan_t[k])[:, None])
            np.minimum(sq, off[..., 0] * off[..., 0] + off[..., 1] * off[..., 1], out=sq)
        top = sq[valid].max()
        near = valid & (sq >= top_threshold(np.array(top))) if np.isfinite(top) else valid  # (NaN: every one)
        row, sample, robot = np.nonzero(near)
    d = np.full(len(row), np.inf)
    for offset in range(-2, 3):
        k = np.clip(index[row] + offset, 0, horizon - 2)
        off = _segment_offset(seg[row, sample, robot], plan_t[k, robot], plan_t[k + 1, robot] - plan_t[k, robot])
        np.minimum(d, norm2d(off), out=d)
    return float(d.max())


def _segment_offset(points, a, ab):
    """Vectors from the closest points of the segments a → a + ab to the points (broadcast)."""
    rel = points - a
    ll = ab[..., 0] * ab[..., 0] + ab[..., 1] * ab[..., 1]
    dot = rel[..., 0] * ab[..., 0] + rel[..., 1] * ab[..., 1]
    u = np.clip(dot / np.where(ll > 0, ll, 1.0), 0.0, 1.0)
    return rel - u[..., None] * ab
