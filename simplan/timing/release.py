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

from simplan.timing.meetings import Records, meeting_records
from simplan.timing.phase import PhaseTable, derivatives, edge_rates, norm2d, phase_limits, worst_ratio
from simplan.timing.reference import Reference, held_at_rest
from simplan.timing.team import TeamPhase

TAIL_RATE_CAP = 4.0  # a released robot may run up to 4× the plan's own pace (still within its limits)
TAIL_STRETCH_S = 0.25  # plan seconds per stretch of a released robot's own phase (before merging)
MERGE_RATIO = 0.8  # neighbouring stretches merge while their limits are within this ratio
END_WINDOW = 32  # grid samples at the plan's end where never_released_last looks first (then 4×, …)


def release_points(grid_positions: np.ndarray, grid: np.ndarray, distance: float, pairs=None) -> np.ndarray:
    """(N,) plan time after which each robot no longer interacts (module docstring, step 1); pairs:
    the samples' meetings.meeting_records (made here if None), or their close_pairs Meetings."""
    n, g, _ = grid_positions.shape
    out = np.zeros(n)
    if n < 2:
        return out
    if pairs is None:
        pairs = meeting_records(grid_positions, distance)
    if isinstance(pairs, Records):  # each robot's last meeting, read off without listing the pairs
        return np.where(pairs.last >= 0, np.maximum(out, grid[np.maximum(pairs.last, 0)]), out)
    ri, gi, rj, gj = pairs
    earlier = np.minimum(gi, gj)
    # The latest grid index per robot (grid times increase): flags and a reverse argmax, which is
    # what np.maximum.at over the times gives, without its per-element cost.
    met = np.zeros((n, g), bool)
    met[ri, earlier] = True
    met[rj, earlier] = True
    last = g - 1 - np.argmax(met[:, ::-1], axis=1)
    return np.where(met.any(axis=1), np.maximum(out, grid[last]), out)


def never_released_last(team: TeamPhase, grid_positions: np.ndarray, grid: np.ndarray, distance: float) -> bool:
    """True when time_release(team, release_points(grid_positions, grid, distance)) is sure to be None,
    found without the release points of the whole plan: some robot that finishes last on the team
    clock meets another robot at two plan times past the team phase's last joint. Its release point is
    then past that joint, time_release keeps it on the team clock, and nothing beats the team's
    makespan. The meeting is looked for with meeting_records on the plan's end only, in windows that
    grow from the end up to a quarter of the plan (on a crowd one meets within the last few samples).
    False says nothing."""
    n, g, _ = grid_positions.shape
    edges = team.edges
    if n < 2 or g == 0 or len(edges) < 2 or not distance > 0:
        return False
    # grid indices whose release point keeps a robot on the team clock: time_release's rule (a suffix)
    held = np.searchsorted(edges, grid - 1e-9) >= len(edges) - 1
    if not held.any():
        return False
    first = int(np.argmax(held))
    finish = team.ref.finish_times()
    last_ones = finish == finish.max()
    width = END_WINDOW
    while width <= max(END_WINDOW, g // 4):  # (beyond a quarter of the plan the full records cost little more)
        lo = max(first, g - width)
        if (meeting_records(grid_positions[:, lo:], distance).last[last_ones] >= 0).any():
            return True
        if lo == first:
            return False
        width *= 4
    return False


def time_release(team: TeamPhase, release: np.ndarray, v_max, a_max: float, j_max: float, dt: float):
    """The team reference with every robot released at the first phase joint at or after its release
    point; None when that cannot finish before the team (RuntimeError when ruckig cannot time a tail).
    """
    ref, spline = team.ref, team.spline
    n = ref.n_robots
    v_max = np.broadcast_to(np.asarray(v_max, float), (n,))
    end = float(team.edges[-1])
    finish = ref.finish_times()
    tails, ders = {}, None
    for i in range(n):
        k = int(np.searchsorted(team.edges, release[i] - 1e-9))
        if k < len(team.edges) - 1:  # else it interacts until the end: stays on the team clock
            rows, t_k = team.marks[k]
            rate_k = (
                float(team.table.sample(np.array([t_k]), end)[0, 1]) if t_k < team.table.duration else 0.0
            )
            if ders is None:  # the team spline's derivatives, once: each robot's are their columns
                ders = derivatives(spline)
            own = [_robot_spline(x, i) for x in [spline, *ders]]
            tails[i] = _Tail(team.table.head(rows, t_k), own, float(team.edges[k]), end, rate_k)
    # Unshrunk tails are the fastest they can get: when even those do not beat the team, stop here.
    lim = (a_max, j_max)
    best = [tails[i].fastest((v_max[i], *lim), dt) if i in tails else finish[i] for i in range(n)]
    if not tails or max(best) >= finish.max():
        return None
    sampled = {i: tail.timed((v_max[i], *lim), dt) for i, tail in tails.items()}
    steps = max([len(ref.t)] + [s0 + len(p) for s0, p, _, _ in sampled.values()])
    t = np.arange(steps) * dt
    pos, vel, acc = held_at_rest(ref.positions, ref.velocities, ref.accelerations, steps)
    for i, (s0, p, v, a) in sampled.items():  # the tail's samples, then at rest at its goal
        pos[i, s0:], vel[i, s0:], acc[i, s0:] = held_at_rest(p, v, a, steps - s0)
    return Reference.sampled(t, pos, vel, acc, dt, "release", ref.max_path_deviation_m, ref.stretch)


def _robot_spline(spline: BSpline, i: int) -> BSpline:  # (of a derivative too: splder works by column)
    # construct_fast: the team spline is already valid (BSpline() re-checks it, ~0.1 ms a call)
    c = np.ascontiguousarray(spline.c[:, 2 * i : 2 * i + 2])
    return BSpline.construct_fast(spline.t, c, spline.k, extrapolate=False)


class _Tail:
    """One released robot: the team phase up to plan time `start` (head), then its own pieces to `end`
    from rate0 (τ̈ = 0 at the hand-over), at rest."""

    def __init__(self, head: PhaseTable, own: list, start: float, end: float, rate0: float):
        # own: the robot's spline and its first three derivatives
        self.head, self.own, self.end, self.rate0 = head, own, end, rate0
        k = max(1, int(np.ceil((end - start) / TAIL_STRETCH_S - 1e-9)))
        fine = np.linspace(start, end, 40 * k + 1)
        norms = [norm2d(d(fine)) for d in own[1:]]
        self.bounds = [
            np.maximum(np.maximum.reduceat(x[:-1], np.arange(0, 40 * k, 40)), x[40::40]) for x in norms
        ]
        self.edges = np.linspace(start, end, k + 1)

    def _table(self, lim, scale):
        edges, local = _merge(self.edges, [phase_limits(b, *lim, TAIL_RATE_CAP) for b in zip(*self.bounds)])
        lims = [(r * scale, ac * scale**2, j * scale**3) for r, ac, j in local]
        caps = [self.rate0] + [min(a[0], b[0]) for a, b in zip(lims[:-1], lims[1:])] + [0.0]
        v = edge_rates(np.array(caps), np.diff(edges), *np.array([x[1:] for x in lims]).T)
        v[0] = self.rate0  # continuity with the team phase at the hand-over
        table = self.head.head(self.head.n_rows, self.head.duration)
        for m, x in enumerate(lims):
            table.add_solved(edges[m], edges[m + 1], v[m], v[m + 1], *x)
        return table

    def fastest(self, lim, dt) -> float:
        """Finish time with the unshrunk limits (shrinking only lengthens it), on the samples."""
        return int(np.ceil(self._table(lim, 1.0).duration / dt - 1e-9)) * dt

    def timed(self, lim, dt):
        """(first sample index, positions, velocities, accelerations) from just before the hand-over to
        the end, within the limits on the samples (shrunk and re-solved while they are not)."""
        s0 = max(0, int(self.head.duration / dt) - 1)  # one sample before: the jerk across the joint
        scale = 1.0
        for _attempt in range(12):
            table = self._table(lim, scale)
            t = np.arange(s0, int(np.ceil(table.duration / dt - 1e-9)) + 1) * dt
            pos, vel, acc = _sample_robot(self.own, table, self.end, t)
            worst = worst_ratio(vel[None], acc[None], dt, *lim)
            if worst <= 1.0:
                return s0, pos, vel, acc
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


def _sample_robot(own: list, table: PhaseTable, end: float, t: np.ndarray):
    s = table.sample(t, end)
    tau = np.clip(s[:, 0], own[0].t[0], own[0].t[-1])
    rate, acc = s[:, 1:2], s[:, 2:3]
    d1 = own[1](tau)
    pos, vel, accel = own[0](tau), d1 * rate, own[2](tau) * rate**2 + d1 * acc
    vel[-1], accel[-1] = 0.0, 0.0
    return pos, vel, accel
