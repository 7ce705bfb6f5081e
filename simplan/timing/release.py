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
from simplan.timing.paths import merge_run
from simplan.timing.phase import (
    PhaseTable,
    derivatives,
    edge_rates,
    phase_limits,
    stretch_max_norm2d,
    worst_ratio,
)
from simplan.timing.reference import Reference
from simplan.timing.team import TeamPhase

TAIL_RATE_CAP = 4.0  # a released robot may run up to 4× the plan's own pace (still within its limits)
TAIL_STRETCH_S = 0.25  # plan seconds per stretch of a released robot's own phase (before merging)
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
    tails, ders, joints = {}, None, {}
    for i in range(n):
        k = int(np.searchsorted(team.edges, release[i] - 1e-9))
        if k < len(team.edges) - 1:  # else it interacts until the end: stays on the team clock
            joints.setdefault(k, []).append(i)
    for k, robots in joints.items():  # the robots released at one joint share its stretch grid
        rows, t_k = team.marks[k]
        rate_k = float(team.table.sample(np.array([t_k]), end)[0, 1]) if t_k < team.table.duration else 0.0
        if ders is None:  # the team spline's derivatives, once: each robot's are their columns
            ders = derivatives(spline)
        start = float(team.edges[k])
        bounds = _stretch_bounds(ders, robots, start, end)
        for r, i in enumerate(robots):
            own = [_robot_spline(x, i) for x in [spline, *ders]]
            tails[i] = _Tail(team.table.head(rows, t_k), own, start, end, rate_k, [b[:, r] for b in bounds])
    # Unshrunk tails are the fastest they can get: when even those do not beat the team, stop here.
    lim = (a_max, j_max)
    best = [tails[i].fastest((v_max[i], *lim), dt) if i in tails else finish[i] for i in range(n)]
    if not tails or max(best) >= finish.max():
        return None
    sampled = {i: tail.timed((v_max[i], *lim), dt) for i, tail in tails.items()}
    steps = max([len(ref.t)] + [s0 + len(p) for s0, p, _, _ in sampled.values()])
    t = np.arange(steps) * dt
    # Each robot's row: the team's samples up to its tail's first (all of them if it has none), then
    # the tail's, each held at rest at its last position after its end: what held_at_rest of the
    # team's arrays gives with every tail's held_at_rest written over it, each sample written once.
    out = [np.empty((n, steps, 2)) for _ in range(3)]
    team_arrays = (ref.positions, ref.velocities, ref.accelerations)
    for i in range(n):
        s0, *tail = sampled.get(i, (steps, None, None, None))
        _put_held(out, i, 0, s0, [x[i] for x in team_arrays])
        if tail[0] is not None:
            _put_held(out, i, s0, steps, tail)
    return Reference.sampled(t, *out, dt, "release", ref.max_path_deviation_m, ref.stretch)


def _put_held(out, i, lo: int, hi: int, arrays) -> None:
    """out[·][i, lo:hi] = held_at_rest(*arrays, hi - lo) (arrays: (S, 2) positions, velocities and
    accelerations), or its first hi - lo samples where S is longer."""
    m = min(hi - lo, len(arrays[0]))
    for dst, src in zip(out, arrays):
        dst[i, lo : lo + m] = src[:m]
    if lo + m < hi:  # (then m is all of them: held at the last position, at rest)
        out[0][i, lo + m : hi] = arrays[0][-1]
        out[1][i, lo + m : hi] = 0.0
        out[2][i, lo + m : hi] = 0.0


def _stretch_bounds(ders, robots: list, start: float, end: float) -> list:
    """Per derivative (q', q'', q'''): (k, len(robots)), the largest norm of each robot's over each of
    the k stretches of its tail from `start` (one per TAIL_STRETCH_S), on 40 points a stretch, as
    _Tail takes it on its own. The robots' columns of the team's derivatives are evaluated at once (a
    column's values do not depend on the other columns), the largest as phase.stretch_max_norm2d
    takes it (the same float as from every norm)."""
    k = max(1, int(np.ceil((end - start) / TAIL_STRETCH_S - 1e-9)))
    fine = np.linspace(start, end, 40 * k + 1)
    cols = np.ravel([[2 * i, 2 * i + 1] for i in robots])
    out = []
    for d in ders:
        c = np.ascontiguousarray(d.c[:, cols])
        x = BSpline.construct_fast(d.t, c, d.k, extrapolate=False)(fine)
        out.append(stretch_max_norm2d(x.reshape(len(fine), len(robots), 2), 40))
    return out


def _robot_spline(spline: BSpline, i: int) -> BSpline:  # (of a derivative too: splder works by column)
    # construct_fast: the team spline is already valid (BSpline() re-checks it, ~0.1 ms a call)
    c = np.ascontiguousarray(spline.c[:, 2 * i : 2 * i + 2])
    return BSpline.construct_fast(spline.t, c, spline.k, extrapolate=False)


class _Tail:
    """One released robot: the team phase up to plan time `start` (head), then its own pieces to `end`
    from rate0 (τ̈ = 0 at the hand-over), at rest."""

    def __init__(self, head: PhaseTable, own: list, start: float, end: float, rate0: float, bounds: list):
        # own: the robot's spline and its first three derivatives; bounds: _stretch_bounds' columns for it
        self.head, self.own, self.end, self.rate0 = head, own, end, rate0
        self.bounds = bounds
        self.edges = np.linspace(start, end, len(bounds[0]) + 1)  # (_stretch_bounds' stretches)
        self._merged = {}  # per lim: the merged stretches (fastest and timed ask for the same ones)

    def _table(self, lim, scale):
        if lim not in self._merged:
            local = [phase_limits(b, *lim, TAIL_RATE_CAP) for b in zip(*self.bounds)]
            self._merged[lim] = merge_run(self.edges, local)
        edges, local = self._merged[lim]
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


def _sample_robot(own: list, table: PhaseTable, end: float, t: np.ndarray):
    s = table.sample(t, end)
    tau = np.clip(s[:, 0], own[0].t[0], own[0].t[-1])
    rate, acc = s[:, 1:2], s[:, 2:3]
    d1 = own[1](tau)
    pos, vel, accel = own[0](tau), d1 * rate, own[2](tau) * rate**2 + d1 * acc
    vel[-1], accel[-1] = 0.0, 0.0
    return pos, vel, accel
