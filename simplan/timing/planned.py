"""Planned timing (`--timing planned`): the plan executed on its own clock, rest to rest.

The phase runs at rate exactly 1 (t = τ, the plan's dt), through a quintic fitted to the team's
(densified) waypoints with p' = p'' = 0 at both ends, jerk-penalised within the same waypoint
tolerance as the team spline. No ramps, no triangle-inequality margins: a plan that already meets the
2D-norm limits on its own clock is executed in exactly its planned time, where the team timing adds
its own ramps and halves a and j. (No planner here makes such plans yet — 0 of 38 cached plans pass,
docs/makespan.md: they leave their first waypoint at speed — but a plan loaded with `execute` can.)

It is only a candidate: `time_plan` proves it like every reference (proof.prove) and uses it where it
is the shortest proven clock; a plan too fast for its own clock (or handed over in motion) gets None
here or fails its proof, and is slowed by the other timings.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from simplan.plan import Plan
from simplan.smoothing import fit_spline
from simplan.timing.proof import LIMIT_TOLERANCE, limit_ratios
from simplan.timing.reference import Reference
from simplan.timing.team import path_deviation


def time_planned(plan: Plan, fitted, v_max, a_max: float, j_max: float, control_dt: float = 0.01,
                 waypoint_tolerance: float = 0.015) -> Reference | None:  # fmt: skip
    """The plan on its own clock at `control_dt`, from rest to rest; None where its samples break the
    2D-norm limits (v_max per robot or one value). `fitted` = team.team_spline(plan): its densified
    waypoints and knot times are refitted with the ends at rest."""
    positions, tau = fitted[0], fitted[1]
    n = positions.shape[0]
    if surely_too_fast(plan.positions, plan.dt, v_max, j_max, waypoint_tolerance):
        return None  # (the fit below is most of this timing's cost: 4-11 ms on 10 robots)
    spline = fit_spline(positions, tau, waypoint_tolerance, rest_ends=True)
    t_plan = float(tau[-1])
    steps = int(np.ceil(t_plan / control_dt - 1e-9)) + 1
    t = np.arange(steps) * control_dt
    moving = t < t_plan  # from the plan's last time on (at most one control step) at the goal, at rest
    s = np.minimum(t, t_plan)

    def shape(x):
        return x.reshape(steps, n, 2).transpose(1, 0, 2).copy()

    pos = shape(spline(s))
    vel = shape(spline.derivative(1)(s) * moving[:, None])
    acc = shape(spline.derivative(2)(s) * moving[:, None])
    pos[:, ~moving] = positions[:, -1:]
    ref = Reference.sampled(t, pos, vel, acc, control_dt, "planned", float("nan"))
    # the cheap part of the proof first: most plans straight from a sampler are too fast for their clock
    if max(limit_ratios(ref, v_max, a_max, j_max).values()) > 1.0 + LIMIT_TOLERANCE:
        return None
    return replace(ref, max_path_deviation_m=path_deviation(spline, plan.positions))


def surely_too_fast(positions: np.ndarray, dt: float, v_max, j_max: float, tolerance: float) -> bool:
    """Necessary conditions, before any fit: the rest-to-rest fit passes within `tolerance` of every
    waypoint (start and goal exact), so a robot that moves |x_b − x_a| − 2·tolerance in (b − a)·dt
    reaches that mean speed somewhere, and one that leaves (or reaches) rest moves at most j·t³/6 in
    t. Where either exceeds its limit by 5 % (the samples may miss a continuous peak) it cannot pass."""
    n, horizon, _ = positions.shape
    v = np.broadcast_to(np.asarray(v_max, float), (n,))
    m = max(1, int(np.ceil(0.5 / dt)))  # over half a second: 2·tolerance is then a small part
    if horizon > m:
        span = np.linalg.norm(positions[:, m:] - positions[:, :-m], axis=-1).max(axis=1)
        if np.any((span - 2 * tolerance) / (m * dt) > 1.05 * v):
            return True
    k = np.arange(1, min(horizon, 4))
    reach = 1.05 * j_max * (k * dt) ** 3 / 6 + tolerance
    leave = np.linalg.norm(positions[:, k] - positions[:, :1], axis=-1)
    arrive = np.linalg.norm(positions[:, -1 - k] - positions[:, -1:], axis=-1)
    return bool(np.any(leave > reach) or np.any(arrive > reach))
