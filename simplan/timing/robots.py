"""Per-robot timing (`--timing robots`, the default): each robot runs its own time-optimal profile along
its own path, coupled to the others only where the plan has them interact.

1. Paths, not schedules: each robot's smoothed plan path (the team spline, within 1.5 cm of every
   waypoint) is resampled by arc length and re-fitted as a quintic q_i(s), |q_i'| ≈ 1. Its phase s_i(t) is
   a chain of ruckig 1D pieces (rest-free joints, s̈ = 0 there) with per-stretch limits from the local
   derivative bounds (phase.phase_limits): on straight stretches exactly v, a, j; in curves the speed
   the curvature allows. Stretches are merged while their limits differ by < 20 % (every joint costs a
   jerk ramp). Built in paths.py.
2. Coordination kept as precedence (a continuous-time action-dependency graph): on a plan-time grid
   g (0.05 s), robot i at g_a and robot j at g_b with a < b CONFLICT when |p_i(g_a) − p_j(g_b)| < D (the
   plan's own minimum distance minus the tolerance). Then j may not reach arc length S_j(g_b) before i has
   reached S_i(g_a): whoever passed the shared region first in the plan passes it first again (where the
   robots' limits differ, time_plan also tries each zone's order re-chosen: reorder.py). (S_i(g_a)
   moved on, within two grid steps, until i there is clear of j's sample by the proof's clearance + a
   margin: meetings.cleared_leads; released at the grid sample itself, a pair side by side came closer.) Every
   constraint goes from an earlier to a strictly later plan time, so the graph has no cycles (no
   deadlock; the plan's own schedule satisfies all of them but those where the follower already waited
   at its threshold while the leader passed: 0.8 % of a prioritized-astar crowd's records, none on
   diffusion's plans, docs/makespan.md, eleventh session; a lead point cleared_leads moved past the
   follower's plan time can close a cycle, and then the search gives up). Per (follower, leader) pair
   only the record constraints are kept (the leader's index grows with the follower's), found without
   listing every close pair (meetings.meeting_records: a crowd has ~60 close pairs per record).
3. Release times R = W_leader(S_leader) (first time the leader's phase reaches it) are met by the
   follower: a delayed start when it is still at rest at its start, else a slower cruise over the stretch
   before the threshold (the largest of a bisection's scales, scale_search.py), else a stop at the
   threshold and a wait; a threshold that a later repair made early again is repaired again
   (build_profile). Robots are rebuilt Gauss–Seidel until every constraint holds (releases only grow,
   so this ends) or give up: within a budget of profiles (also as soon as a sweep's rebuilds, at their
   rate so far, would spend it), or at once where a lower bound shows some robot must finish after the
   clock to beat (each robot's remaining cruise time, and chain_bounds along the chains of constraints).
   Robots that follow each other both ways for long (ladders: hundreds of constraints each way, where
   this iteration creeps) are first searched as one path each (joint.py), then on their own paths too;
   only robots of the same speed limit are joined, unless that search gives up.
4. Nothing here is trusted: `simplan.timing.proof` checks the sampled reference (limits in the 2D norm,
   swept pairwise distance ≥ plan minimum − tolerance) and time_plan falls back to the team timing.
"""

from __future__ import annotations

import math

import numpy as np

from simplan.timing import scale_search
from simplan.timing.bounds import chain_bounds, cruise_time_to_go
from simplan.timing.meetings import Constraints
from simplan.timing.paths import PathFits, RobotPath
from simplan.timing.phase import PhaseTable, edge_passes, reachable, solved_rows

# Search budget: profiles computed per robot before giving up (bounded cost). Measured over the 38
# plans of scripts/bench/timing_speed.py: every search that succeeded needed at most 30 per robot
# (field-8-s3 prioritized-astar: 234 for 8 robots); those that fail burn whatever they are given.
PROFILES_PER_ROBOT = 50
# ... and at most this many in all (teams of over 32 robots): on the crowds of the map benchmark
# (36-100 robots) no search settled within 50 per robot, and those that would settle need 10-70 times
# more (e-blocks-100, unpolished diffusion: 35 700 profiles, 7.5 s), while a spent budget cost up to
# 1.2 s; the largest team whose search settled, swap-32 orca-bias, needed 924 (docs/makespan.md,
# Eleventh session; 686 since the twelfth's scale search). Twelfth session: on 98 held-out plans half
# this budget lost 5 of 13 wins, twice it won 7 more at a quarter more CPU (docs/makespan.md)
PROFILES_MAX = 32 * PROFILES_PER_ROBOT
# Both × this where the robots' limits differ (a weakened robot in a closed loop): the fallback then is the
# team clock at the slowest robot's limit, which drags every robot to its speed. Measured (sixteenth
# session, d-highway-15x2-6, robot 0 at 0.3 m/s): 19 of 25 replans' timings spent the budget and fell
# back, and robots 2.3 m from it at their closest settled 2.3-2.8 × later than undisturbed; at 4 × (and
# at 20 ×) they settle 1.0-1.1 × later (docs/closed_loop_maps.md)
HETEROGENEOUS_BUDGET = 4


# chain_bounds runs where its first round already comes within this share of the clock to beat. Measured
# (twelfth session, suite, map cache, held-out set and crowds): every bound that ended a search started
# at 0.86 of its clock or more; the 15 that started below 0.6 ended none and cost 0.54 s of the 0.83 s
# all bounds cost (e-blocks-100 orca-bias: 0.23 s, its 1 M constraints sorted). Skipping one changes
# no result: the search then gives up by its other tests.
CHAIN_FROM = 0.6


class Unresolved(RuntimeError):
    """The precedence iteration did not settle (the caller falls back to the team timing)."""


# ---------------------------------------------------------------- one robot's profile

_REACH_DT = 0.005  # s: resolution of the sampled phase used to read off when it reaches an arc length
_SLACK_S = 0.01  # s: a release met this closely counts as met (the proof checks the distances anyway)


class Profile:
    """One robot's phase: ruckig pieces between `edges`, holds, and when it first reaches each edge."""

    def __init__(self, table: PhaseTable, edges: np.ndarray, arrivals: np.ndarray, caps: np.ndarray, base=None):
        self.table, self.edges, self.arrivals, self.caps = table, edges, arrivals, caps
        self._reach = None
        self._base = base  # a Profile of the same path whose table may share a first part of the rows

    @property
    def finish(self) -> float:
        return self.table.duration

    def reach(self, s) -> np.ndarray:
        """First time the phase reaches each arc length in s (linear between 5 ms samples)."""
        if self._reach is None:
            self._reach = _reach_samples(self.table, self.edges[-1], self._base)
            self._base = None
        t, st = self._reach[:2]
        s = np.asarray(s, float)
        # (np.minimum/np.maximum: np.clip's values, without its dispatch cost on these short arrays)
        k = np.minimum(np.searchsorted(st, s - 1e-9, side="left"), len(t) - 1)
        k0 = np.maximum(k - 1, 0)
        ds = st[k] - st[k0]
        f = np.minimum(np.maximum(np.where(ds > 0, (s - st[k0]) / np.where(ds > 0, ds, 1.0), 1.0), 0.0), 1.0)
        return t[k0] + f * (t[k] - t[k0])


def _reach_samples(table: PhaseTable, end: float, base: Profile | None = None):
    """(t, the phase's running maximum at t, its rows as columns, their start times): t every _REACH_DT
    from 0 to the end, the s of PhaseTable.sample(t, end, rates=False), the same floats. Samples
    before the first row that differs from `base`'s table (a profile whose samples are made) are
    base's own: the same rows and start times give the same values there (the start times are a
    running sum, continued from the last shared one)."""
    rows, duration = table._rows, table.duration
    t = np.arange(0.0, duration + _REACH_DT, _REACH_DT)
    same = 0
    if base is not None and base._reach is not None and rows and base.edges[-1] == end:
        old = base.table._rows
        top = min(len(rows), len(old))
        while same < top and (rows[same] is old[same] or rows[same] == old[same]):
            same += 1
    if same == 0:
        if not rows:
            return t, np.maximum.accumulate(np.full(len(t), float(end))), None, None
        cols = np.array(rows).T
        starts = np.r_[0.0, np.cumsum(cols[0])[:-1]]
        return t, np.maximum.accumulate(_phase_at(cols, starts, duration, end, t)), cols, starts
    _, old_st, old_cols, old_starts = base._reach
    new = np.array(rows[same:]).reshape(-1, 5).T
    cols = np.concatenate([old_cols[:, :same], new], axis=1)
    # starts[k] = starts[k − 1] + duration[k − 1], on from the last shared start (same as one cumsum)
    starts = np.concatenate([old_starts[:same], np.cumsum(np.r_[old_starts[same - 1], cols[0, same - 1 : -1]])[1:]])
    upto = starts[same] if same < len(rows) else np.inf
    m = int(np.searchsorted(t, min(upto, duration, base.table.duration), side="left"))  # t < all three
    m = min(m, len(old_st))
    st = np.empty(len(t))
    st[:m] = old_st[:m]
    if m < len(t):
        tail = _phase_at(cols, starts, duration, end, t[m:])
        st[m:] = np.maximum.accumulate(np.r_[old_st[m - 1], tail])[1:] if m else np.maximum.accumulate(tail)
    return t, st, cols, starts


def _phase_at(cols: np.ndarray, starts: np.ndarray, duration: float, end: float, t: np.ndarray) -> np.ndarray:
    """s at times t of the phase whose rows are cols (5, R) with start times `starts` and which lasts
    `duration`: PhaseTable.sample(t, end, rates=False)'s arithmetic."""
    out = np.full(len(t), float(end))
    inside = t < duration
    i = np.maximum(np.searchsorted(starts, t[inside], side="right") - 1, 0)  # (≤ len − 1 already)
    dt = t[inside] - starts[i]
    out[inside] = cols[1, i] + cols[2, i] * dt + cols[3, i] * dt**2 / 2 + cols[4, i] * dt**3 / 6
    return out


def _profile(edges, lims, caps, start_hold=0.0, holds=None, acc_jerk=None) -> Profile:
    """Ruckig pieces between the edges with edge rates capped by `caps` (0 = rest), holds {edge: s};
    acc_jerk: the lims' accelerations and jerks as two rows, if known."""
    holds = holds or {}
    table, arrivals = _pieces(edges, lims, caps, start_hold, holds, acc_jerk, len(lims))
    table.add_hold(edges[-1], holds.get(len(lims), 0.0))
    return Profile(table, edges, arrivals, caps)


def _acc_jerk(lims) -> np.ndarray:
    return np.array([lim[1:] for lim in lims]).T


def _pieces(edges, lims, caps, start_hold, holds, acc_jerk, count: int):
    """(the PhaseTable of the start hold and the first `count` pieces, each with the hold at the edge
    before it; the arrival at each of the first count + 1 edges). The edge rates see every stretch."""
    acc_jerk = _acc_jerk(lims) if acc_jerk is None else acc_jerk
    return _pieces_again(None, edges, lims, caps, start_hold, holds, acc_jerk, count)[0]


class _Solved:
    """What _Stretches solved last: its inputs, both passes' edge rates, and the table's rows with the
    rows and duration at each edge, so the next call solves again only where something changed."""

    def __init__(self, **kw):
        self.__dict__.update(kw)


def _pieces_again(last: _Solved | None, edges, lims, caps, start_hold, holds, acc_jerk, count: int):
    """(_pieces(edges, lims, caps, start_hold, holds, acc_jerk, count), the _Solved to pass next time):
    the same table and arrivals, reusing `last` (the previous call's _Solved) where the inputs agree.
    A search step changes the caps and limits of a few stretches only; each pass of edge_rates then
    changes rates from there only until it is back on the old ones (each rate is a function of its
    neighbour's and its own inputs), and the pieces before the first stretch whose rates, limits or
    hold changed are the old ones (their durations summed in the same order)."""
    edges = np.asarray(edges, float)
    caps = np.array(caps, float)
    n = len(edges) - 1
    same = last is not None and n >= 1 and (last.edges is edges or np.array_equal(last.edges, edges))
    if same:
        room = last.room
        if acc_jerk is last.acc_jerk or np.array_equal(acc_jerk, last.acc_jerk):
            acc, jerk, changed_aj = last.acc, last.jerk, np.zeros(0, np.int64)
        else:
            acc, jerk = np.asarray(acc_jerk[0], float).tolist(), np.asarray(acc_jerk[1], float).tolist()
            changed_aj = np.flatnonzero((np.asarray(acc_jerk) != last.acc_jerk).any(axis=0))
        forward, v, start = _rates_again(last, caps, room, acc, jerk, changed_aj)
        start = min(start, count, len(last.arrivals) - 1)
        start = _first_change(last, lims, holds, start_hold, start)
    else:
        room = (0.9 * np.diff(edges)).tolist()
        acc, jerk = np.asarray(acc_jerk[0], float).tolist(), np.asarray(acc_jerk[1], float).tolist()
        forward, v = edge_passes(caps.tolist(), room, acc, jerk)  # (edge_rates')
        start = 0
    e = last.e if same else edges.tolist()
    if start > 0:
        rows, duration = last.rows[: last.ends[start]], last.arrivals[start]
        ends, arrivals = last.ends[: start + 1], last.arrivals[: start + 1]
    else:
        rows, duration = [], 0.0
        if start_hold > 0:
            rows.append((start_hold, 0.0, 0.0, 0.0, 0.0))
            duration += start_hold
        ends, arrivals = [len(rows)], [start_hold]
    solved = solved_rows
    for k in range(start, count):
        if k:
            hold = holds.get(k, 0.0)
            if hold > 0:
                rows.append((hold, e[k], 0.0, 0.0, 0.0))
                duration += hold
        rate, a, j = lims[k]
        piece, seconds = solved(e[k], e[k + 1], v[k], v[k + 1], float(rate), float(a), float(j))
        rows.extend(piece)
        duration += seconds
        arrivals.append(duration)
        ends.append(len(rows))
    memo = _Solved(edges=edges, e=e, room=room, acc_jerk=acc_jerk, acc=acc, jerk=jerk, caps=caps, lims=list(lims),
                   start_hold=start_hold, holds=dict(holds), forward=forward, rates=v, rows=rows, ends=ends,
                   arrivals=arrivals)  # fmt: skip
    return (PhaseTable.of_rows(rows, duration), np.array(arrivals[: count + 1])), memo


def _rates_again(last: _Solved, caps: np.ndarray, room, acc, jerk, changed_aj: np.ndarray):
    """(forward pass, edge rates, the first piece whose rates changed) of _pieces_again on last's edges;
    changed_aj: the stretches whose acceleration or jerk changed."""
    n = len(room)
    changed_cap = np.flatnonzero(caps != last.caps)
    # the forward pass: rate k + 1 from rate k, caps[k + 1] and stretch k (rate 0: caps[0])
    lo = min(_ends(changed_cap, 0) + _ends(changed_aj + 1, 0) + [n + 1])
    hi = max(_ends(changed_cap, -1) + _ends(changed_aj + 1, -1) + [-1])
    forward, old = last.forward, last.forward
    moved_lo, moved_hi = n + 1, -1
    if lo <= n:
        forward, cap = list(old), caps.tolist()
        if lo == 0:
            forward[0] = cap[0]
            if cap[0] != old[0]:
                moved_lo = moved_hi = 0
        for k in range(max(lo - 1, 0), n):
            x = cap[k + 1]
            if x > forward[k]:
                x = reachable(forward[k], room[k], acc[k], jerk[k], x)
            forward[k + 1] = x
            if x != old[k + 1]:
                moved_lo, moved_hi = min(moved_lo, k + 1), k + 1
            elif k + 1 > hi:
                break  # back on the old rates, with the old inputs from here on
    # the backward pass: rate k from rate k + 1, forward[k] and stretch k (rates 0 and n: forward's)
    lo2 = min([moved_lo] + _ends(changed_aj, 0))
    hi2 = max([moved_hi] + _ends(changed_aj, -1))
    v, old = last.rates, last.rates
    first = n
    if hi2 >= 0:
        v = list(old)
        v[0], v[n] = forward[0], forward[n]
        first = 0 if v[0] != old[0] else (n if v[n] != old[n] else n + 1)
        for k in range(min(hi2, n - 1), 0, -1):
            x = forward[k]
            if x > v[k + 1]:
                x = reachable(v[k + 1], room[k], acc[k], jerk[k], x)
            v[k] = x
            if x != old[k]:
                first = min(first, k)
            elif k < lo2:
                break  # back on the old rates, with the old inputs below
    # piece k runs from rate k to rate k + 1
    return forward, v, max(first - 1, 0) if first <= n else n


def _first_change(last: _Solved, lims, holds, start_hold, start: int) -> int:
    """The first piece before `start` whose limits or hold (at its first edge) differ from last's."""
    if start_hold != last.start_hold:
        return 0
    for k in set(holds) ^ set(last.holds):
        start = min(start, k)
    for k, h in holds.items():
        if k < start and h != last.holds.get(k, h):
            start = k
    old = last.lims
    for k in range(start):
        if lims[k] is not old[k] and lims[k] != old[k]:
            return k
    return start


def _ends(indices: np.ndarray, which: int) -> list:
    """[indices[which]] as an int, or [] when there are none."""
    return [int(indices[which])] if len(indices) else []


def free_profile(path: RobotPath) -> Profile:
    caps = np.r_[path.rate0, [min(a[0], b[0]) for a, b in zip(path.lims[:-1], path.lims[1:])], 0.0]
    return _profile(path.edges, path.lims, caps)


class Budget:
    """How many more profiles the search may compute (its cost is bounded whatever the plan); a test
    of one arrival counts as the profile it stands for (_Stretches.arrival)."""

    def __init__(self, profiles: int):
        self.left = profiles

    def spend(self) -> None:
        self.left -= 1
        if self.left < 0:
            raise Unresolved("search budget spent")


class _Stretches:
    """Edges, per-stretch limits, edge caps and holds of one profile under construction."""

    reuse = True  # each call reuses what the one before solved (_pieces_again)

    def __init__(self, prof: Profile, lims, budget: Budget):
        self.edges, self.lims, self.caps, self.holds = prof.edges, list(lims), prof.caps, {}
        self.acc_jerk = _acc_jerk(lims)  # (the search scales rates only: these change at splits)
        self.budget = budget
        self.solved = None  # what the last call solved (_pieces_again)
        self.last = prof  # the last profile built (the next one's samples start from its)

    def profile(self, start_hold: float, lims=None, caps=None) -> Profile:
        self.budget.spend()
        return self.built(start_hold, lims, caps)

    def built(self, start_hold: float, lims=None, caps=None) -> Profile:
        """profile(), not counted in the budget (the one a counted arrival test already chose)."""
        lims = self.lims if lims is None else lims
        caps = self.caps if caps is None else caps
        table, arrivals = self._pieces(start_hold, lims, caps, len(lims))
        table.add_hold(self.edges[-1], self.holds.get(len(lims), 0.0))  # (as _profile)
        self.last = Profile(table, self.edges, arrivals, caps, self.last if self.reuse else None)
        return self.last

    def arrival(self, k: int, start_hold: float, lims=None, caps=None) -> float:
        """profile(...).arrivals[k] (and a profile of the budget), solving only the pieces before k."""
        self.budget.spend()
        lims = self.lims if lims is None else lims
        caps = self.caps if caps is None else caps
        return float(self._pieces(start_hold, lims, caps, k)[1][k])

    def _pieces(self, start_hold, lims, caps, count):
        """_pieces(...) of this profile's edges and holds, solved again only where they changed since
        the last call (_pieces_again; reuse=False: the plain _pieces, what tests compare it with)."""
        if not self.reuse:
            return _pieces(self.edges, lims, caps, start_hold, self.holds, self.acc_jerk, count)
        out, self.solved = _pieces_again(
            self.solved, self.edges, lims, caps, start_hold, self.holds, self.acc_jerk, count
        )
        return out

    def edge_at(self, s: float, past: float = 1e-3) -> int:
        """Index of the edge at arc length s (an edge within 1 mm below, or within `past` above),
        splitting a stretch there if needed. A threshold takes past=0: arriving at an edge past it
        is arriving at it earlier (measured: 13 ms early where the robot leaves a stop, 1 mm before)."""
        k = int(np.searchsorted(self.edges, s + past, side="right")) - 1
        if s - self.edges[k] <= 1e-3:
            return k
        k += 1
        self.edges = _inserted(self.edges, k, s)
        self.lims.insert(k, self.lims[k - 1])
        self.acc_jerk = np.concatenate((self.acc_jerk[:, :k], self.acc_jerk[:, k - 1 : k], self.acc_jerk[:, k:]), axis=1)
        self.caps = _inserted(self.caps, k, self.lims[k][0])
        self.holds = {(e if e < k else e + 1): h for e, h in self.holds.items()}
        return k


def _inserted(values: np.ndarray, k: int, x: float) -> np.ndarray:
    """np.insert(values, k, x) for a 1D float array (without its generic dispatch: a search splits
    stretches thousands of times)."""
    out = np.empty(len(values) + 1)
    out[:k], out[k], out[k + 1 :] = values[:k], x, values[k:]
    return out


def build_profile(
    path: RobotPath, releases, lead_points=(), give_up_s=math.inf, budget=None, free=None
) -> Profile:
    """The fastest profile found that reaches each threshold s no earlier than its release time R
    (releases: (s, R) pairs). See the module docstring, step 3.

    Delays stay local: the robot slows down only after the last point before the threshold where it is
    itself a leader (lead_points), so delaying a follower never delays whoever waits for it at an
    earlier point (which could feed back, and the iteration would creep instead of settling).
    Raises Unresolved as soon as the robot would finish after give_up_s (nothing to gain any more).
    free: the path's free_profile if made already (nothing here changes a profile's arrays).
    """
    prof = free_profile(path) if free is None else free
    st = _Stretches(prof, path.lims, budget or Budget(10**9))
    start_hold, slowed, last = 0.0, False, 0.0
    lead_points = np.sort(np.asarray(lead_points, float))
    merged: dict = {}
    for s_thr, due in releases:  # one release per threshold: the latest
        merged[s_thr] = max(due, merged.get(s_thr, 0.0))
    items = sorted(merged.items())
    thresholds, dues = np.array([x[0] for x in items]), np.array([x[1] for x in items]) - _SLACK_S
    i, backs, hopeless = 0, 0, set()  # hopeless: a threshold its own repair left early
    while i < len(items):  # the next threshold the current profile reaches too early (one vector test,
        # not a call per threshold: a robot in a crowd has thousands; the same comparisons elementwise)
        early = np.flatnonzero(prof.reach(thresholds[i:]) < dues[i:])
        if len(early):
            i += int(early[0])
        else:  # a later repair can make an earlier threshold early again (a split joint reshapes the
            # stretch it falls in): go back to it, else the caller rebuilds the same profile forever
            early = [b for b in np.flatnonzero(prof.reach(thresholds[:i]) < dues[:i]) if b not in hopeless]
            if not early or backs >= len(items):  # (a bound: repairs could undo each other)
                break
            i, backs = int(early[0]), backs + 1
        s_thr, due = items[i]
        i += 1
        k = st.edge_at(s_thr, past=0.0)
        before = lead_points[lead_points < st.edges[k] - 1e-3]
        w_s = max(last, float(before[-1]) if len(before) else 0.0)
        if w_s <= 1e-3 and not slowed and path.rate0 == 0.0:  # still at its start: just leave later
            start_hold += max(0.0, due - st.arrival(k, start_hold))
            prof = st.profile(start_hold)
        elif k > 0:
            w0 = st.edge_at(w_s)
            k = int(np.searchsorted(st.edges, s_thr - 1e-3))  # may have shifted
            prof = _slow_or_stop(st, start_hold, w0, k, due, prof)
            slowed = True
        last = max(last, float(st.edges[k]))  # (a threshold gone back to is behind the last one)
        if prof.reach(thresholds[i - 1 : i])[0] < dues[i - 1]:
            hopeless.add(i - 1)
        if prof.finish > give_up_s:
            raise Unresolved(f"a robot would finish after {give_up_s:.2f} s")
    return prof


def _slow_or_stop(st: _Stretches, start_hold: float, w0: int, k: int, due: float, prof: Profile) -> Profile:
    """Arrive at edge k no earlier than `due`: the largest cruise scale f on stretches w0..k that does
    it (scale_search.largest_scale; prof: the profile before this repair, for its first guess), else stop at edge
    k and wait there. Updates st (caps, holds)."""
    if k <= w0:
        w0 = k - 1

    def scaled(f):
        c = st.caps.copy()
        c[w0 + 1 : k + 1] *= f
        return c, st.lims[:w0] + [(r * f, a, j) for r, a, j in st.lims[w0:k]] + st.lims[k:]

    def arrival(f):  # (only the arrival at k decides: the whole profile is built for the scale kept)
        c, sl = scaled(f)
        return st.arrival(k, start_hold, sl, c)

    t0, t1 = (float(x) for x in prof.reach([st.edges[w0], st.edges[k]]))
    f = scale_search.largest_scale(arrival, due, t0, t1)
    if f is not None:
        st.caps, st.lims = scaled(f)
        return st.built(start_hold)  # (counted: its arrival test)
    # Stop 1 cm before the threshold (being AT it early is the conflict) and wait there.
    s_k, s_w = float(st.edges[k]), float(st.edges[w0])
    h = st.edge_at(max(s_k - 0.01, 0.5 * (s_k + s_w)))
    k = int(np.searchsorted(st.edges, s_k - 1e-9))  # the split shifted it
    h = min(h, k - 1)  # (a hold AT the threshold comes after reaching it: stop at the edge before)
    st.caps = st.caps.copy()
    st.caps[h] = 0.0
    st.holds[h] = st.holds.get(h, 0.0) + max(0.0, due - st.arrival(k, start_hold))
    return st.profile(start_hold)


# alone_too_slow: on teams of ALONE_FROM robots or more (where fitting every path costs 0.1 s and more),
# 1 in ALONE_EVERY robots (those with the longest paths) is timed alone before every path is fitted
ALONE_FROM = 32
ALONE_EVERY = 8


def alone_too_slow(fits: PathFits, limits_v, a_max: float, j_max: float, v0, give_up_s: float) -> None:
    """Raise time_robots' first Unresolved (a robot alone on its path needs more than give_up_s) where
    the free profiles of a few robots already show it: 1 in ALONE_EVERY, those with the longest paths
    (on a crowd plan whose team clock is short the robots alone need longer than it, and fitting every
    robot's path first costs more than the rest of that call). Their paths are fits.paths(...)' own, so
    their free profiles are the very floats time_robots would compare; the value named is the largest
    of theirs (time_robots' is every robot's largest: the same where they hold the slowest). Nothing
    raised says nothing (time_robots then looks at every robot)."""
    n = fits.n
    if n < ALONE_FROM:
        return
    tries = np.argsort(-fits.lengths, kind="stable")[: -(-n // ALONE_EVERY)]
    paths = fits.paths(limits_v, a_max, j_max, v0, robots=tries.tolist(), sampled=False)
    slowest = max([free_profile(p).finish for p in paths if p.q is not None] + [0.0])
    if slowest > give_up_s:
        raise Unresolved(f"a robot alone on its path needs {slowest:.2f} s, more than {give_up_s:.2f} s")


def time_robots(
    paths: list[RobotPath], constraints, give_up_s: float, sweeps: int = 60, regroup=None, budget_scale: int = 1,
    ladders: str = "same",
) -> list:  # fmt: skip
    """Profiles for every robot that satisfy every constraint (Gauss–Seidel over robots). constraints:
    a list, or a function that makes it (called only once no robot alone is already too slow).
    regroup: a joint.Regroup, whose Joints (ladder groups timed as one: joint.py) are searched first,
    their profiles handed back per robot and `settled` set where they are the result; or None (every
    robot on its own). budget_scale: the search budgets × this
    (HETEROGENEOUS_BUDGET where the robots' limits differ). ladders: "same" (ladder groups of robots of the
    same speed limit, joined across limits where that search gives up) or "across" (joined across limits
    only; Unresolved where no ladder joins robots of different limits)."""
    profiles = [free_profile(p) if p.q is not None else None for p in paths]
    _none_alone_too_slow(profiles, give_up_s)  # (before the constraints are made)
    constraints = constraints() if callable(constraints) else constraints
    if not isinstance(constraints, Constraints):  # a list of (follower, threshold, leader, lead) tuples
        rows = list(constraints)
        constraints = Constraints(*(np.array([c[k] for c in rows], t) for k, t in enumerate((int, float) * 2)))

    def budget():
        return Budget(budget_scale * min(PROFILES_PER_ROBOT * len(paths), PROFILES_MAX))

    # The ladder groupings to search, in turn (joint.Regroup.groupings: robots of one speed limit, then, where
    # that search gives up, joined across limits; None: every robot on its own)
    groupings = [None] if regroup is None else regroup.groupings(paths, constraints, ladders)
    if not groupings:
        raise Unresolved("no ladder joins robots of different limits")
    for k, groups in enumerate(groupings):
        joint = None if groups is None else regroup(paths, constraints, groups)
        try:
            return _grouped(paths, constraints, give_up_s, sweeps, profiles, budget, joint)
        except Unresolved:
            if k + 1 == len(groupings):
                raise
    raise AssertionError("unreachable: the last grouping returns or raises")


def _grouped(paths, constraints, give_up_s, sweeps, profiles, budget, joint) -> list:
    """time_robots' search: the ladder groups' (joint, a joint.Joint; None: none) first, then the robots'
    own (see there)."""
    if joint is None:
        return _search(paths, constraints, give_up_s, sweeps, profiles, budget())
    # The groups' search first; where it gives up, the robots' own runs on a budget of its own (on the
    # budget it left, a closed loop's replan with a ladder fell back to a clock 7 s later than the
    # robots' own search alone settles: docs/closed_loop_maps.md, eighteenth session). Where it
    # settles, the robots' own runs too, on a budget of its own, and is kept unless the groups' makespan
    # is shorter (measured, thirteenth session: it was longer on 4 of 347 plans; docs/makespan.md), or
    # the same while the robots finish sooner in all: where one robot sets the makespan on either path
    # (a weakened robot in a closed loop, outside the groups), the groups' are the better result for the rest.
    ahead = joint.entity_profiles(profiles, free_profile)
    try:
        grouped = _search(joint.entities, joint.constraints, give_up_s, sweeps, ahead, budget())
        found = joint.robot_profiles(grouped)
    except Unresolved:
        return _search(paths, constraints, give_up_s, sweeps, profiles, budget())
    beat = max(p.finish for p in found if p is not None)
    try:
        own = _search(paths, constraints, min(give_up_s, beat), sweeps, profiles, budget())
    except Unresolved:
        own = None
    if own is not None and _finish_sum(own) <= _finish_sum(found):
        return own
    joint.settled = True
    return found


def _finish_sum(profiles) -> float:
    return sum(p.finish for p in profiles if p is not None)


def _none_alone_too_slow(profiles, give_up_s: float) -> None:
    slowest = max([p.finish for p in profiles if p is not None] + [0.0])
    if slowest > give_up_s:
        raise Unresolved(f"a robot alone on its path needs {slowest:.2f} s, more than {give_up_s:.2f} s")


def _search(paths, constraints, give_up_s, sweeps, free, budget) -> list:
    """time_robots' Gauss–Seidel search from the free profiles `free`, within `budget`."""
    n = len(paths)
    profiles = list(free)
    _none_alone_too_slow(profiles, give_up_s)
    moving = np.array([p.q is not None for p in paths], bool)
    keep = moving[constraints.fol] if len(constraints.fol) else np.zeros(0, bool)
    fol, thr, lead, lead_s = (np.asarray(x)[keep] for x in constraints)
    fol, lead, thr, lead_s = fol.astype(int), lead.astype(int), thr.astype(float), lead_s.astype(float)
    due = np.zeros(len(fol))
    mine = _indices_by(fol, n)  # (np.flatnonzero(fol == j) for every j, in one sort)
    led = _indices_by(lead, n)
    leads = [lead_s[k] for k in led]
    followers = [np.unique(fol[k]) for k in led]
    lead_time = np.zeros(len(fol))  # when each constraint's leader reaches its point, on its current profile

    def update_leader(i):
        if profiles[i] is not None and len(led[i]):
            lead_time[led[i]] = profiles[i].reach(lead_s[led[i]])

    for i in range(n):
        update_leader(i)
    # A robot that may not reach thr before due finishes no earlier than due − slack + the rest of its
    # path at its stretches' cruise rates (no profile of the search runs faster): once that passes
    # give_up_s for any robot the search cannot succeed (dues only grow), so stop before building.
    rest = np.zeros(len(fol))
    for j in range(n):
        if len(mine[j]):
            rest[mine[j]] = cruise_time_to_go(paths[j], thr[mine[j]])
    eps = _SLACK_S + _REACH_DT
    # (chain_bounds' first round is this; from far below the clock its rounds cost more than they end)
    if len(fol) and (lead_time - eps + rest).max() > CHAIN_FROM * give_up_s:
        bounds = chain_bounds(paths, fol, thr, lead, lead_s, lead_time, rest, led, eps, give_up_s)
        if bounds.max() - 1e-6 > give_up_s:  # (the margin: the running maximum's offsets round)
            raise Unresolved(f"robot {int(np.argmax(bounds))} cannot finish before {give_up_s:.2f} s")
    for _sweep in range(sweeps):
        # the same test for every robot at once, before any is rebuilt (dues only grow: one that
        # fails it now fails it when its turn comes, after the robots before it cost their profiles)
        late = np.maximum(due, lead_time) - _SLACK_S - _REACH_DT + rest
        if len(late) and late.max() > give_up_s:
            raise Unresolved(f"robot {fol[int(np.argmax(late))]} cannot finish before {give_up_s:.2f} s")
        # The robots this sweep must rebuild: those early now (a robot's profile changes only at its
        # turn and its dues only grow, so each is still early then); the rest are tested at their turn.
        early = np.zeros(n, bool)
        for j in range(n):
            idx = mine[j]
            if len(idx):
                early[j] = not np.all(profiles[j].reach(thr[idx]) >= np.maximum(due[idx], lead_time[idx]) - _SLACK_S)
        if not early.any():
            return profiles
        ahead = np.cumsum(early[::-1])[::-1] - early  # early robots after each one
        dirty = np.zeros(n, bool)  # a leader of theirs rebuilt this sweep: their dues may have grown
        left0, rebuilt = budget.left, 0
        for j in range(n):
            idx = mine[j]
            if len(idx) == 0:
                continue
            due[idx] = np.maximum(due[idx], lead_time[idx])  # releases only grow, so the iteration ends
            if (due[idx] - _SLACK_S - _REACH_DT + rest[idx]).max() > give_up_s:  # (reach: ±5 ms)
                raise Unresolved(f"robot {j} cannot finish before {give_up_s:.2f} s")
            if not early[j] and (not dirty[j] or np.all(profiles[j].reach(thr[idx]) >= due[idx] - _SLACK_S)):
                continue
            releases = list(zip(thr[idx].tolist(), due[idx].tolist()))
            profiles[j] = build_profile(paths[j], releases, leads[j], give_up_s, budget, free[j])
            update_leader(j)
            dirty[followers[j]] = True
            if profiles[j].finish > give_up_s:
                raise Unresolved(f"robot {j} would finish after {give_up_s:.2f} s")
            rebuilt += 1
            need = (left0 - budget.left) / rebuilt * ahead[j]  # the robots still due, at this sweep's rate
            if need > budget.left:
                raise Unresolved(f"search budget would be spent: {ahead[j]} robots still to rebuild this sweep")
    raise Unresolved("precedence constraints did not settle")


def _indices_by(values: np.ndarray, n: int) -> list[np.ndarray]:
    """[np.flatnonzero(values == j) for j in range(n)] (ascending indices) from one stable sort."""
    order = np.argsort(values, kind="stable")
    return np.split(order, np.searchsorted(values[order], np.arange(1, n)))
