"""Release timing (`--timing release`): the team clock while a robot still interacts, its own pace after.

1. Release points from the plan. Two robots INTERACT at plan times (a, b) when the smoothed plan puts
   robot i at plan time a and robot j at plan time b closer than the interaction distance (the plan's
   minimum + a pad + one grid step, as for the per-robot timing). Robot i's release point g_i is the
   latest min(a, b) over all its interacting pairs: from there on its path meets nobody that is not
   already past.
2. Why that keeps the coordination: every robot stays on the team phase τ(t) up to its release point,
   so for every interacting pair (i at a, j at b, b ≤ a) robot j passes b on the team clock
   (b ≤ g_j), at T(b), and robot i reaches a no earlier than T(min(a, g_i)) ≥ T(b): whoever was there
   first in the plan is there first again, at the team schedule's own spacing. Two robots that are
   both past their release points are, at any moment, at plan times whose pairs do not interact.
   Still nothing is trusted: the proof checks the sampled reference and time_plan falls back.
3. After its release a robot runs its OWN phase along its own smoothed path (the team spline's
   columns, so position, velocity and acceleration are continuous at the hand-over: it leaves at a
   joint of the team phase, where τ̈ = 0) with limits from its own derivative bounds, per stretch,
   at its own speed limit (a weakened robot's team clock is everyone's slowest limit; its partners'
   tails are not), and may run faster than the plan's own pace.
"""

from __future__ import annotations

import numpy as np
from scipy.interpolate import BSpline
from scipy.spatial import cKDTree

from simplan.timing.phase import PhaseTable, edge_rates, norm2d, phase_limits, worst_ratio
from simplan.timing.reference import Reference
from simplan.timing.team import TeamPhase

TAIL_RATE_CAP = 4.0  # a released robot may run up to 4× the plan's own pace (still within its limits)
TAIL_STRETCH_S = 0.25  # plan seconds per stretch of a released robot's own phase (before merging)
MERGE_RATIO = 0.8  # neighbouring stretches merge while their limits are within this ratio


def release_points(grid_positions: np.ndarray, grid: np.ndarray, distance: float) -> np.ndarray:
    """(N,) plan time after which each robot no longer interacts (module docstring, step 1)."""
    n, g, _ = grid_positions.shape
    out = np.zeros(n)
    if n < 2:
        return out
    pairs = cKDTree(grid_positions.reshape(-1, 2)).query_pairs(distance, output_type="ndarray")
    ri, gi = np.divmod(pairs[:, 0], g)
    rj, gj = np.divmod(pairs[:, 1], g)
    cross = ri != rj
    earlier = grid[np.minimum(gi, gj)[cross]]
    np.maximum.at(out, ri[cross], earlier)
    np.maximum.at(out, rj[cross], earlier)
    return out


def time_release(team: TeamPhase, release: np.ndarray, v_max, a_max: float, j_max: float, dt: float):
    """The team reference with every robot released at the first phase joint at or after its release
    point (RuntimeError when ruckig cannot time a tail)."""
    ref, spline = team.ref, team.spline
    n = ref.n_robots
    v_max = np.broadcast_to(np.asarray(v_max, float), (n,))
    end = float(team.edges[-1])
    tables: list[PhaseTable | None] = []
    for i in range(n):
        k = int(np.searchsorted(team.edges, release[i] - 1e-9))
        if k >= len(team.edges) - 1:
            tables.append(None)  # interacts until the end: stays on the team clock
            continue
        rows, t_k = team.marks[k]
        rate_k = float(team.table.sample(np.array([t_k]), end)[0, 1]) if t_k < team.table.duration else 0.0
        own = _robot_spline(spline, i)
        tables.append(
            _tail(
                team.table.head(rows, t_k),
                own,
                float(team.edges[k]),
                end,
                rate_k,
                (v_max[i], a_max, j_max),
                dt,
            )
        )
    if all(t is None for t in tables):
        return None
    steps = max([len(ref.t)] + [int(np.ceil(t.duration / dt - 1e-9)) + 1 for t in tables if t is not None])
    t = np.arange(steps) * dt
    pos, vel, acc = (
        np.repeat(x[:, -1:], steps, axis=1) for x in (ref.positions, ref.velocities, ref.accelerations)
    )
    for x, y in ((pos, ref.positions), (vel, ref.velocities), (acc, ref.accelerations)):
        x[:, : len(ref.t)] = y
    vel[:, len(ref.t) :], acc[:, len(ref.t) :] = 0.0, 0.0
    for i, table in enumerate(tables):
        if table is None:
            continue
        pos[i], vel[i], acc[i] = _sample_robot(_robot_spline(spline, i), table, end, t)
    return Reference(
        t=t,
        positions=pos,
        velocities=vel,
        accelerations=acc,
        control_dt=float(dt),
        stretch=ref.stretch,
        duration_s=float(t[-1]),
        max_path_deviation_m=ref.max_path_deviation_m,
        method="release",
    )


def _robot_spline(spline: BSpline, i: int) -> BSpline:
    return BSpline(spline.t, spline.c[:, 2 * i : 2 * i + 2], spline.k, extrapolate=False)


def _tail(head: PhaseTable, own: BSpline, start: float, end: float, rate0: float, lim, dt):
    """head + the robot's own pieces from plan time `start` (at rate0, τ̈ = 0) to `end`, at rest."""
    k = max(1, int(np.ceil((end - start) / TAIL_STRETCH_S - 1e-9)))
    edges = np.linspace(start, end, k + 1)
    fine = np.linspace(start, end, 40 * k + 1)
    norms = [norm2d(own.derivative(o)(fine)) for o in (1, 2, 3)]
    bounds = [np.maximum(np.maximum.reduceat(x[:-1], np.arange(0, 40 * k, 40)), x[40::40]) for x in norms]
    local = [phase_limits(b, *lim, TAIL_RATE_CAP) for b in zip(*bounds)]
    edges, local = _merge(edges, local)
    scale = 1.0
    for _attempt in range(12):
        lims = [(r * scale, ac * scale**2, j * scale**3) for r, ac, j in local]
        caps = [rate0] + [min(a[0], b[0]) for a, b in zip(lims[:-1], lims[1:])] + [0.0]
        v = edge_rates(np.array(caps), np.diff(edges), *np.array([x[1:] for x in lims]).T)
        v[0] = rate0  # continuity with the team phase at the hand-over
        table = head.head(head.n_rows, head.duration)
        for m, x in enumerate(lims):
            table.add_solved(edges[m], edges[m + 1], v[m], v[m + 1], *x)
        t = np.arange(int(np.ceil(table.duration / dt - 1e-9)) + 1) * dt
        _, vel, acc = _sample_robot(own, table, end, t)
        worst = worst_ratio(vel[None], acc[None], dt, lim[0], lim[1], lim[2])
        if worst <= 1.0:
            return table
        scale *= worst ** (-1.0 / 3.0) * 0.98
    raise RuntimeError("a released robot's tail exceeds its limits")


def _merge(edges, local):
    out_e, out_l = [edges[0]], [local[0]]
    for e, lim in zip(edges[1:-1], local[1:]):
        if all(min(x, y) >= MERGE_RATIO * max(x, y) for x, y in zip(out_l[-1], lim)):
            out_l[-1] = tuple(min(x, y) for x, y in zip(out_l[-1], lim))
        else:
            out_e.append(float(e))
            out_l.append(lim)
    out_e.append(edges[-1])
    return np.array(out_e), out_l


def _sample_robot(own: BSpline, table: PhaseTable, end: float, t: np.ndarray):
    s = table.sample(t, end)
    tau = np.clip(s[:, 0], own.t[0], own.t[-1])
    rate, acc = s[:, 1:2], s[:, 2:3]
    d1 = own.derivative(1)(tau)
    pos, vel, accel = own(tau), d1 * rate, own.derivative(2)(tau) * rate**2 + d1 * acc
    vel[-1], accel[-1] = 0.0, 0.0
    return pos, vel, accel
