"""Time-parameterise a Plan with ruckig: one team clock, rest to rest, v/a/j limits in the 2D norm.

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
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from ruckig import InputParameter, Result, Ruckig, Trajectory
from scipy.interpolate import BSpline

from simplan.plan import Plan
from simplan.scenario import Limits
from simplan.smoothing import densify, fit_spline

_MAX_KNOT_DT = 0.1  # s of plan time between spline knots at most (plans are 0.1 s by default)
_TOL = 1e-6  # relative slack on the limits checked on the samples (float noise)


@dataclass(frozen=True, eq=False)
class Reference:
    """What the controllers track, on one team clock."""

    t: np.ndarray  # (S,) seconds, starting at 0, step control_dt
    positions: np.ndarray  # (N, S, 2)
    velocities: np.ndarray  # (N, S, 2)
    accelerations: np.ndarray  # (N, S, 2)
    control_dt: float
    stretch: float  # ≥ 1: how much slower than the plan's own schedule
    duration_s: float
    max_path_deviation_m: float  # largest distance from the planned polyline

    @property
    def n_robots(self) -> int:
        """Number of robots N."""
        return self.positions.shape[0]

    def __post_init__(self):
        # p, v, a stacked per sample so sample() is one interpolation (it runs at the control rate).
        object.__setattr__(self, "_pva", np.stack(self._arrays, axis=0).transpose(2, 0, 1, 3).copy())

    @property
    def _arrays(self):
        return (self.positions, self.velocities, self.accelerations)

    def sample(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(p, v, a), each (N, 2), at time t: linear between samples, held at the ends."""
        x = float(t) / self.control_dt
        last = len(self.t) - 1
        if x <= 0:
            out = self._pva[0]
        elif x >= last:
            out = self._pva[last]
        else:
            i = int(x)
            f = x - i
            out = self._pva[i] + f * (self._pva[i + 1] - self._pva[i])
        return out[0], out[1], out[2]

    def to_dict(self) -> dict:
        """The `timing` section of report.json."""
        return {
            "duration_s": self.duration_s,
            "stretch": self.stretch,
            "control_dt": self.control_dt,
            "max_path_deviation_m": self.max_path_deviation_m,
        }


def time_plan(
    plan: Plan,
    limits: Limits,
    control_dt: float = 0.01,
    initial_velocity: np.ndarray | None = None,
    waypoint_tolerance: float = 0.015,
    segments: int = 12,
) -> Reference:
    """Turn a Plan into a Reference at `control_dt` that starts (and ends) at rest, within `limits`.

    initial_velocity (N, 2): the robots' current velocities, so a closed loop hands over without
    stopping: the phase starts moving (see below). Default: at rest.
    waypoint_tolerance: how far a smoothing spline may pass from a waypoint (0 → always interpolate).
    segments: the phase may cruise at a different rate in each of this many equal stretches of plan
    time (1 → one rate for the whole plan); the faster of the two timings is kept.
    """
    # Coarse plans are the polyline through their waypoints: add points on it (≤ 0.1 s apart), so the
    # spline follows the segments instead of swinging wide between few knots.
    sub = max(1, math.ceil(plan.dt / _MAX_KNOT_DT - 1e-9))
    positions = densify(plan.positions, sub)
    n, horizon, _ = positions.shape
    tau = np.arange(horizon) * (plan.dt / sub)
    t_plan = float(tau[-1])
    v0 = None if initial_velocity is None else np.asarray(initial_velocity, float).reshape(n, 2)
    if v0 is not None and not np.any(v0):
        v0 = None

    spline = fit_spline(positions, tau, waypoint_tolerance)
    rate, acc, jerk = _phase_limits(_derivative_bounds(spline, tau), limits)
    rate0 = 0.0
    if v0 is not None:
        # Hand-over: the phase starts at the rate that best explains v0 along the planned directions;
        # an interpolant that starts exactly along v0 is used when it costs little speed, else the
        # controller absorbs the (small) velocity mismatch.
        d1 = spline.derivative(1)(0.0).reshape(n, 2)
        rate0 = float(np.clip((d1 * v0).sum() / max((d1 * d1).sum(), 1e-12), 0.0, rate))
        if rate0 > 1e-3:
            clamped = fit_spline(positions, tau, 0.0, start_derivative=v0 / rate0)
            limits_c = _phase_limits(_derivative_bounds(clamped, tau), limits)
            if limits_c[0] >= 0.9 * rate:
                spline, (rate, acc, jerk) = clamped, limits_c
                rate0 = min(rate0, rate)

    constant = _time_constant(spline, t_plan, rate0, (rate, acc, jerk), control_dt, limits)
    best = constant
    if segments > 1 and t_plan > 0:
        varied = _time_segmented(spline, tau, t_plan, rate0, segments, control_dt, limits)
        if varied is not None and varied[0][-1] < constant[0][-1]:
            best = varied  # never slower than the one-rate phase
    ref_t, pos, vel, accel, stretch = best
    return Reference(
        t=ref_t,
        positions=pos,
        velocities=vel,
        accelerations=accel,
        control_dt=float(control_dt),
        stretch=float(stretch),
        duration_s=float(ref_t[-1]),
        max_path_deviation_m=_path_deviation(spline, plan.positions),
    )


def _derivative_bounds(spline: BSpline, tau: np.ndarray) -> tuple[float, float, float]:
    """Largest 2D norm of p', p'', p''' over all robots, on a dense τ grid (samples verify later)."""
    grid = np.linspace(tau[0], tau[-1], 40 * (len(tau) - 1) + 1)
    out = []
    for order in (1, 2, 3):
        d = spline.derivative(order)(grid)  # (G, N·2)
        norms = np.linalg.norm(d.reshape(len(grid), -1, 2), axis=-1)
        out.append(float(norms.max()))
    return tuple(out)


def _phase_limits(bounds, limits: Limits) -> tuple[float, float, float]:
    """τ̇max, τ̈max, τ⃛max so that ṗ, p̈, p⃛ stay within the 2D-norm limits (see module docstring)."""
    big = 1e-9
    v_b, a_b, j_b = bounds
    rate = 1.0
    if v_b > big:
        rate = min(rate, limits.v_max / v_b)
    if a_b > big:
        rate = min(rate, np.sqrt(0.5 * limits.a_max / a_b))
    if j_b > big:
        rate = min(rate, np.cbrt(0.5 * limits.j_max / j_b))
    if v_b <= big:  # nobody moves: the phase just runs at plan speed
        return rate, 100.0, 1000.0
    acc = (limits.a_max - a_b * rate**2) / v_b
    jerk_left = limits.j_max - j_b * rate**3
    if 3 * a_b * rate * acc > 0.5 * jerk_left:
        acc = 0.5 * jerk_left / (3 * a_b * rate)
    jerk = (jerk_left - 3 * a_b * rate * acc) / v_b
    return float(rate), float(acc), float(jerk)


# ---------------------------------------------------------------- phase and samples


def _solve_phase(t_plan, rate0, rate, acc, jerk) -> Trajectory:
    inp = InputParameter(1)
    inp.current_position, inp.current_velocity, inp.current_acceleration = [0.0], [rate0], [0.0]
    inp.target_position, inp.target_velocity, inp.target_acceleration = [t_plan], [0.0], [0.0]
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = [rate], [acc], [jerk]
    traj = Trajectory(1)
    result = Ruckig(1).calculate(inp, traj)
    if result not in (Result.Working, Result.Finished):
        raise RuntimeError(f"ruckig failed to time the team phase: {result}")
    return traj


def _sample(spline: BSpline, phase: Trajectory, t_plan: float, dt: float):
    steps = int(np.ceil(phase.duration / dt - 1e-9)) + 1
    t = np.arange(steps) * dt
    s = np.empty((steps, 3))
    for k, tk in enumerate(t):
        p, v, a = phase.at_time(min(tk, phase.duration))
        s[k] = p[0], v[0], a[0]
    return _map_phase(spline, t, s)


def _map_phase(spline: BSpline, t: np.ndarray, s: np.ndarray):
    """(τ, τ̇, τ̈) samples → positions, velocities, accelerations of every robot (chain rule)."""
    n2, steps = spline.c.shape[1], len(t)
    # Past the end of its domain (a fast hand-over that overshoots) the spline extrapolates smoothly.
    tau, rate, acc = s[:, 0], s[:, 1:2], s[:, 2:3]
    d0, d1, d2 = (spline.derivative(o)(tau) if o else spline(tau) for o in (0, 1, 2))
    pos, vel, accel = d0, d1 * rate, d2 * rate**2 + d1 * acc
    # The last sample is the goal at rest exactly (ruckig lands there up to float noise).
    vel[-1], accel[-1] = 0.0, 0.0

    def shape(x):
        return x.reshape(steps, n2 // 2, 2).transpose(1, 0, 2).copy()

    return t, shape(pos), shape(vel), shape(accel)


def _time_constant(spline, t_plan, rate0, phase_limits, dt, limits):
    """One ruckig phase with one cruise rate; limits shrunk until the samples satisfy them."""
    rate, acc, jerk = phase_limits
    for _attempt in range(12):
        phase = _solve_phase(t_plan, rate0, rate, acc, jerk)
        ref_t, pos, vel, accel = _sample(spline, phase, t_plan, dt)
        worst = _worst_ratio(vel, accel, dt, limits)
        if worst <= 1.0:
            break
        # Shrink everything; the kinematic terms scale like τ̇, τ̇², τ̇³ so a cube root suffices.
        shrink = worst ** (-1.0 / 3.0) * 0.98
        rate, acc, jerk = rate * shrink, acc * shrink**2, jerk * shrink**3
    stretch = 1.0 / rate if rate < 1.0 - 1e-9 else 1.0
    return ref_t, pos, vel, accel, stretch


def _time_segmented(spline, tau, t_plan, rate0, segments, dt, limits):
    """The phase split into equal stretches of plan time, each with its own cruise rate and ruckig limits
    from its own derivative bounds, joined state to state at rest-free boundaries (τ̈ = 0 there).

    Boundary rates are capped by what the neighbouring stretch can brake or speed up to (a forward and a
    backward pass, with half the acceleration budget as margin for the jerk ramps). Still one team phase:
    every robot stays on its planned path on the same clock. None when it cannot satisfy the limits.
    """
    edges = np.linspace(0.0, t_plan, segments + 1)
    local = []
    for a, b in zip(edges[:-1], edges[1:]):
        inside = tau[(tau >= a - 1e-9) & (tau <= b + 1e-9)]
        grid = np.unique(np.r_[a, inside, b])
        local.append(_phase_limits(_derivative_bounds(spline, grid), limits))
    scale = 1.0
    for _attempt in range(8):
        lims = [(r * scale, ac * scale**2, j * scale**3) for r, ac, j in local]
        lengths = np.diff(edges)
        v = np.array(
            [min(rate0, lims[0][0])] + [min(lims[k][0], lims[k + 1][0]) for k in range(segments - 1)] + [0.0]
        )
        for k in range(segments):  # forward: reachable from the left
            v[k + 1] = min(v[k + 1], np.sqrt(v[k] ** 2 + lims[k][1] * lengths[k]))
        for k in range(segments - 1, -1, -1):  # backward: able to brake for the right
            v[k] = min(v[k], np.sqrt(v[k + 1] ** 2 + lims[k][1] * lengths[k])) if k > 0 else v[k]
        try:
            pieces = [
                _solve_segment(edges[k], edges[k + 1], v[k], v[k + 1], *lims[k]) for k in range(segments)
            ]
        except RuntimeError:
            return None
        ref_t, pos, vel, accel = _sample_pieces(spline, pieces, dt)
        worst = _worst_ratio(vel, accel, dt, limits)
        if worst <= 1.0:
            stretch = max(1.0, 1.0 / min(r for r, _, _ in lims))
            return ref_t, pos, vel, accel, stretch
        scale *= worst ** (-1.0 / 3.0) * 0.98
    return None


def _solve_segment(a, b, v_a, v_b, rate, acc, jerk) -> Trajectory:
    inp = InputParameter(1)
    inp.current_position, inp.current_velocity, inp.current_acceleration = [a], [v_a], [0.0]
    inp.target_position, inp.target_velocity, inp.target_acceleration = [b], [v_b], [0.0]
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = [max(rate, v_a, v_b)], [acc], [jerk]
    traj = Trajectory(1)
    if Ruckig(1).calculate(inp, traj) not in (Result.Working, Result.Finished):
        raise RuntimeError("ruckig could not join two phase stretches")
    return traj


def _sample_pieces(spline: BSpline, pieces: list, dt: float):
    """Sample consecutive 1D phase trajectories on one clock, then map through the spline like _sample."""
    starts = np.cumsum([0.0] + [p.duration for p in pieces])
    steps = int(np.ceil(starts[-1] / dt - 1e-9)) + 1
    t = np.arange(steps) * dt
    s = np.empty((steps, 3))
    for k, tk in enumerate(t):
        i = min(int(np.searchsorted(starts, tk, side="right")) - 1, len(pieces) - 1)
        p, v, a = pieces[i].at_time(min(tk - starts[i], pieces[i].duration))
        s[k] = p[0], v[0], a[0]
    return _map_phase(spline, t, s)


def _worst_ratio(vel, accel, dt, limits: Limits) -> float:
    """Largest (measured / limit) of speed, acceleration and finite-difference jerk, 2D norms."""
    v = np.linalg.norm(vel, axis=-1).max() / limits.v_max / (1 + _TOL)
    a = np.linalg.norm(accel, axis=-1).max() / limits.a_max / (1 + _TOL)
    j = 0.0
    if accel.shape[1] > 1:
        j = np.linalg.norm(np.diff(accel, axis=1), axis=-1).max() / dt / limits.j_max / (1 + _TOL)
    return float(max(v, a, j))


def _path_deviation(spline: BSpline, plan_positions: np.ndarray, per_segment: int = 8) -> float:
    """Largest distance from the reference path (the spline) to the robot's planned polyline.

    A point of the spline between waypoints k and k+1 is compared with the polyline segments k-2..k+2
    (its own stretch of the plan), which keeps this linear in the plan length.
    """
    n, horizon, _ = plan_positions.shape
    if horizon < 2:
        return 0.0
    tau = np.linspace(0.0, spline.t[-1], per_segment * (horizon - 1) + 1)
    pts = spline(tau).reshape(len(tau), n, 2)  # (G, N, 2)
    seg_of = np.minimum((np.arange(len(tau)) // per_segment), horizon - 2)
    window = np.clip(seg_of[:, None] + np.arange(-2, 3)[None], 0, horizon - 2)  # (G, 5)
    a = plan_positions[:, window].transpose(1, 2, 0, 3)  # (G, 5, N, 2)
    ab = plan_positions[:, window + 1].transpose(1, 2, 0, 3) - a
    rel = pts[:, None] - a
    ll = (ab * ab).sum(-1)
    s = np.clip((rel * ab).sum(-1) / np.where(ll > 0, ll, 1.0), 0.0, 1.0)
    d = np.linalg.norm(rel - s[..., None] * ab, axis=-1).min(axis=1)  # (G, N)
    return float(d.max())
