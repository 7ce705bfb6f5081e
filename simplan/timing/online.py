"""Online per-robot timing (`--timing online`): the plan's order of passage executed forward in time.

The per-robot search (robots.py) builds whole profiles and repairs them Gauss–Seidel; in crowds every
delay feeds back through hundreds of neighbours and it gives up. This one cannot: it simulates all
robots together, step by step, each along its own fitted path (paths.robot_paths: arc length, phase
limits per stretch) as fast as its jerk-limited phase allows, under one rule — a robot never commits
to passing a point its leader has not yet passed.

1. Order of passage (`plan_order`): the per-robot timing's conflicts (interaction_grid's distance,
   meetings.close_pairs on the plan grid): robot i at plan time g_a and robot j at g_b > g_a closer than
   that distance mean j may not reach arc length S_j(g_b) before i has reached S_i(g_a). Where j stands
   still in the plan, the constraint is put where j FIRST reaches that arc length (g_f); when g_f ≤ g_a
   j was already there while i passed (the plan has it wait there) and the constraint is dropped —
   kept, it would contradict the plan itself (meetings.precedence keeps those: hundreds on a crowd).
   Every kept constraint goes from an earlier to a strictly later first-arrival plan time: no cycles.
2. Forward simulation, all robots vectorised, deciding every SUBSTEPS control steps: each robot picks
   the largest phase jerk (of a few levels) after which it can still (a) keep its stretches' rate and
   acceleration caps ahead, (b) stop within the stretches it looks at, and (c) stop (brake.stop,
   closed form) so that it reaches no threshold before its leader is sure to be there. "Sure" is the
   leader's PROMISE: every robot commits, at every step, to never being behind its own fastest stop
   from where it is (a candidate whose stop is behind the last promise is not taken), so the time a
   leader's promise reaches its point is a time the leader is there at the latest. A leader that may
   stop first leaves the follower the room to stop before the threshold; two robots side by side in
   the plan can keep going together at speed. When no level passes (a limit ahead came into view),
   the robot brakes at the hardest limits allowed where it is.
3. Nothing is trusted: time_plan proves the sampled reference (proof.py) and falls back as for the
   other timings; the limits are shrunk and the simulation redone when the samples overshoot.
"""

from __future__ import annotations

import numpy as np

from simplan.timing import brake
from simplan.timing.meetings import Constraints
from simplan.timing.paths import robot_paths
from simplan.timing.proof import limit_ratios
from simplan.timing.reference import Reference
from simplan.timing.robots import Unresolved
from simplan.timing.sampling import sample_phases

STOP_MARGIN_M = 0.003  # a follower stays this far before a threshold its leader has not passed
REACH_TOL_M = 0.03  # a leader within this of its point has passed it (> the margin: no standoff)
# (measured, e-blocks-36 seed 0, the simulation alone: 0.01 → 0.03 with the margin 0.005 → 0.003 took
# diffusion's plan 2.50 → 2.44 × the bound and prioritized-astar's 3.20 → 2.91; the proof still checks)
SAMPLE_S = 0.02  # promises are sampled this often to read off when a leader is sure to be there
HORIZON = 75  # samples looked ahead (1.5 s); later or never counts as "may stop first"
TIME_PAD_S = 0.002  # added to that time (the samples are interpolated)
CHECK_EVERY = 5  # a new promise is checked against the last at every 5th sample
WINDOW = 8  # stretches looked ahead for speed and acceleration caps
ACTIVE = 48  # a follower's nearest constraints checked per step (more: the last one is a hard stop)
JERKS = np.array([1.0, 0.5, 0.15, 0.0, -0.15, -0.5, -1.0])  # levels, × the stretch's jerk
RATE_MARGIN = 0.999  # the path's derivative bounds are sampled: a little under its stretch rates
SUBSTEPS = 2  # control steps per decision
COMPACT_EVERY = 10  # steps between dropping the constraints already met
# Cost bound of every try: robots × decisions (measured ≈ 35 µs CPU each on the shared machine:
# e-blocks-64 prioritized-astar, 64 robots to 110 s, 3.5e5 of them in 12 s; e-blocks-64 diffusion to
# 126 s: 4.0e5). 100 robots over 100+ s are beyond it (a bench cell of e-blocks-100 diffusion passed its
# 900 s without it); over it the best clock is used, with the reason.
DECISIONS = 450_000
STALL_S = 2.0  # every robot at rest this long, none finished: a standoff (give up)


def plan_order(paths, pairs) -> Constraints:
    """The order of passage of the plan (module docstring, step 1) from its close_pairs Meetings, as
    Constraints sorted by (follower, threshold)."""
    ri, gi, rj, gj = pairs
    keep = gi != gj
    ri, gi, rj, gj = ri[keep], gi[keep], rj[keep], gj[keep]
    early = gi < gj
    lead, lead_g = np.where(early, ri, rj), np.where(early, gi, gj)
    fol, fol_g = np.where(early, rj, ri), np.where(early, gj, gi)
    s_grid = np.stack([p.s_grid for p in paths])  # (N, G), non-decreasing along each row
    n, g = s_grid.shape
    thr = s_grid[fol, fol_g]
    # first grid index where the follower reaches thr: one searchsorted over the rows laid end to end
    span = float(s_grid.max()) + 1.0
    flat = (s_grid + span * np.arange(n)[:, None]).ravel()
    first = np.searchsorted(flat, thr + span * fol - 1e-9) - g * fol
    moving = np.array([p.q is not None for p in paths])
    keep = (first > lead_g) & moving[fol]
    fol, thr, lead, lead_s = fol[keep], thr[keep], lead[keep], s_grid[lead[keep], lead_g[keep]]
    if len(fol) == 0:
        return Constraints(*(np.zeros(0, t) for t in (int, float, int, float)))
    # per (follower, leader): only where the leader's point grows with the threshold (the others are
    # implied); ties on thr keep the farthest lead_s
    order = np.lexsort((-lead_s, thr, lead, fol))
    fol, thr, lead, lead_s = fol[order], thr[order], lead[order], lead_s[order]
    pair = (fol * n + lead).astype(float)
    value = pair * span + lead_s
    rec = value > np.r_[-np.inf, np.maximum.accumulate(value)[:-1]]
    fol, thr, lead, lead_s = fol[rec], thr[rec], lead[rec], lead_s[rec]
    order = np.lexsort((thr, fol))
    return Constraints(fol[order], thr[order], lead[order], lead_s[order])


class _Stretches:
    """Every robot's stretches padded to one (N, P) table: past the path's end a stretch of rate 0
    (the robot stops at its end) and the last limits; static robots have length 0."""

    def __init__(self, paths, a_max: float, j_max: float):
        n = len(paths)
        p = max(len(path.lims) for path in paths) + WINDOW + 1
        self.length = np.array([path.length for path in paths])
        self.edges = self.length[:, None] + np.arange(p + 1)[None, :].astype(float)
        self.rate = np.zeros((n, p))
        self.acc, self.jerk = np.full((n, p), a_max), np.full((n, p), j_max)
        for i, path in enumerate(paths):
            k = len(path.lims)
            if path.q is None or k == 0:
                self.edges[i, 0] = 0.0
                continue
            lims = np.array(path.lims)
            self.edges[i, : k + 1] = path.edges
            self.edges[i, k + 1 :] = path.length + np.arange(1, p - k + 1)
            self.rate[i, :k], self.acc[i, :k], self.jerk[i, :k] = lims.T
            self.rate[i, :k] *= RATE_MARGIN
            self.acc[i, k:], self.jerk[i, k:] = lims[-1, 1], lims[-1, 2]


def simulate(paths, order: Constraints, control_dt: float, a_max: float, j_max: float, give_up_s: float):
    """(s, v, a) arrays (N, S): every robot's phase at every control step (module docstring, step 2;
    robots decide every SUBSTEPS control steps)."""
    dt = SUBSTEPS * control_dt
    sub_t = control_dt * np.arange(1, SUBSTEPS + 1)  # the control samples within a step
    n = len(paths)
    st = _Stretches(paths, a_max, j_max)
    r = np.arange(n)
    rows = r[:, None]
    ahead = np.arange(WINDOW)
    s, a = np.zeros(n), np.zeros(n)
    v = np.array([p.rate0 for p in paths], float)
    k = np.zeros(n, int)
    look = SAMPLE_S * np.arange(HORIZON)  # promise samples from now (s)
    checks = look[::CHECK_EVERY]
    fol, thr, lead, lead_s = order
    hist = [(s, v, a)]
    span = float(st.length.max()) + 10.0
    offset = span * r[:, None]
    promise, p_s0, p_t0 = None, s.copy(), np.zeros(n)
    still, now = 0, 0.0
    for step in range(int(np.ceil(give_up_s / dt))):
        if step % COMPACT_EVERY == 0:
            live = s[lead] < lead_s - REACH_TOL_M
            fol, thr, lead, lead_s = fol[live], thr[live], lead[live], lead_s[live]
            starts = np.searchsorted(fol, np.arange(n + 1))
        done = (s >= st.length - 1e-9) & (v <= 1e-9)
        if done.all():
            break
        while True:  # the stretch each robot is in (they only move forward)
            past = s >= st.edges[r, k + 1]
            if not past.any():
                break
            k += past
        win = k[:, None] + ahead
        e0, rate = st.edges[rows, win], st.rate[rows, win]
        acc_w, jerk_w = st.acc[rows, win], st.jerk[rows, win]
        # the jerk it may use this step: its stretch's, and the next one's too if it may get there
        cross = s + v * dt + np.abs(a) * dt**2 + jerk_w[:, 0] * dt**3 >= e0[:, 1]
        j_cmd = np.where(cross, np.minimum(jerk_w[:, 0], jerk_w[:, 1]), jerk_w[:, 0])
        acc_c = np.minimum.accumulate(acc_w, 1)  # the limits any motion up to each stretch keeps
        jerk_c = np.minimum.accumulate(np.c_[j_cmd, jerk_w[:, 1:]], 1)
        acc_lo, jerk_lo = acc_c[:, -1], jerk_c[:, -1]
        window_end = st.edges[r, k + WINDOW]
        if promise is None:
            promise, _ = brake.stop(v, a, acc_lo, jerk_lo)

        # candidates (N, C): one jerk each for this step
        jc = JERKS[None, :] * j_cmd[:, None]
        s1 = s[:, None] + v[:, None] * dt + a[:, None] * dt**2 / 2 + jc * dt**3 / 6
        v1 = v[:, None] + a[:, None] * dt + jc * dt**2 / 2
        a1 = a[:, None] + jc * dt
        ok = (v1 >= -1e-12) & ~((a1 < 0) & (v1 < a1 * a1 / (2 * jerk_lo[:, None]) - 1e-12))
        # rate and acceleration caps of the stretches ahead (N, C, W)
        d = e0[:, None, :] - s1[..., None]
        need = brake.distance_to(v1[..., None], a1[..., None], rate[:, None, :], acc_c[:, None, :], jerk_c[:, None, :])
        ok &= (need <= d + 1e-12).all(-1)
        over_acc = np.abs(a1)[..., None] - acc_w[:, None, :]
        ramp = np.maximum(over_acc, 0.0) / jerk_c[:, None, :]
        ok &= ((over_acc <= 1e-12) | ((v1[..., None] + np.abs(a1)[..., None] * ramp) * ramp <= d)).all(-1)
        # its stop (the promise it would make): within the window and never behind its last promise
        parts, _ = brake.stop(v1[..., None], a1[..., None], acc_lo[:, None, None], jerk_lo[:, None, None])
        end = s1 + parts.end_x[..., 0]
        ok &= end <= window_end[:, None] + 1e-12
        last = p_s0[:, None] + promise_at(promise, now + dt - p_t0[:, None] + checks[None, :])
        ok &= (s1[..., None] + parts.at(checks) >= last[:, None, :] - 1e-9).all(-1)

        # ... and before every threshold whose leader is not sure to be there by then. Only the
        # thresholds some candidate's stop reaches matter: each follower's list is sorted by thr.
        if len(fol):
            idx = starts[:-1, None] + np.arange(ACTIVE)[None, :]
            valid = idx < starts[1:, None]
            idx = np.minimum(idx, len(fol) - 1)
            raw = np.where(valid, thr[idx], np.inf)
            cut = max(1, int((raw < end.max(1, keepdims=True) + STOP_MARGIN_M).sum(1).max()))
            idx, valid, g_thr = idx[:, :cut], valid[:, :cut], raw[:, :cut]
            g_lead, q = lead[idx], lead_s[idx] - REACH_TOL_M
            g_thr = np.where(s[g_lead] >= q, np.inf, g_thr)
            # every leader's promise sampled ahead (N, H): when is it sure to be past q?
            env = p_s0[:, None] + promise_at(promise, now - p_t0[:, None] + look[None, :])
            m = np.searchsorted((env + offset).ravel(), q + span * g_lead) - HORIZON * g_lead
            m = np.clip(m, 1, HORIZON)
            m0, m1 = m - 1, np.minimum(m, HORIZON - 1)
            x0, x1 = env[g_lead, m0], env[g_lead, m1]
            frac = np.clip(np.where(x1 > x0, (q - x0) / np.where(x1 > x0, x1 - x0, 1.0), 1.0), 0.0, 1.0)
            due = np.where(m < HORIZON, look[m0] + frac * SAMPLE_S + TIME_PAD_S, np.inf)
            if cut == ACTIVE:  # more beyond: stop before the last one looked at
                due[:, -1] = np.where(valid[:, -1], np.inf, due[:, -1])
                g_thr[:, -1] = np.where(valid[:, -1], raw[:, -1], g_thr[:, -1])
            at = s1[..., None] + parts.at(np.maximum(due - dt, 0.0)[:, None, :])
            at = np.where(np.isfinite(due)[:, None, :], at, end[..., None])
            ok &= (at < g_thr[:, None, :] - STOP_MARGIN_M).all(-1)

        # None passes (a limit ahead came into view): its fastest stop at the limits allowed now
        stuck = ~ok.any(axis=1) & ~done
        pick = np.argmax(ok, axis=1)
        jerk = jc[r, pick]
        tau = sub_t[None, :]
        s_sub = s[:, None] + v[:, None] * tau + a[:, None] * tau**2 / 2 + jerk[:, None] * tau**3 / 6
        v_sub = v[:, None] + a[:, None] * tau + jerk[:, None] * tau**2 / 2
        a_sub = a[:, None] + jerk[:, None] * tau
        if stuck.any():
            # (at the acceleration allowed here; the jerk allowed here while it still speeds up, else
            # the least of the stretches it stops in, so that it ends at s̈ = 0 wherever it stops)
            acc_now = np.minimum(acc_w[stuck, 0], acc_w[stuck, 1])
            jerk_stop = np.where(a[stuck] > 0, j_cmd[stuck], jerk_lo[stuck])
            _, under = brake.stop(v[stuck], a[stuck], acc_now, jerk_stop)
            jerk_stop = np.where(under, j_cmd[stuck], jerk_stop)
            halt, _ = brake.stop(v[stuck, None], a[stuck, None], acc_now[:, None], jerk_stop[:, None])
            x, vs, as_ = brake.state_at(halt, tau)
            s_sub[stuck], v_sub[stuck], a_sub[stuck] = s[stuck, None] + x, np.maximum(vs, 0.0), as_
        s_sub[done], v_sub[done], a_sub[done] = st.length[done, None], 0.0, 0.0
        # snap the last micrometres (the creep towards an end would otherwise never arrive)
        snap = (np.abs(st.length - s_sub[:, -1]) < 1e-5) & (v_sub[:, -1] < 1e-4) & (np.abs(a_sub[:, -1]) < 1e-2)
        s_sub[snap, -1], v_sub[snap, -1], a_sub[snap, -1] = st.length[snap], 0.0, 0.0
        s, v, a = s_sub[:, -1].copy(), v_sub[:, -1].copy(), a_sub[:, -1].copy()
        promise, _ = brake.stop(v, a, acc_lo, jerk_lo)  # what every robot commits to now
        p_s0, p_t0 = s.copy(), np.full(n, now + dt)
        now += dt
        hist += [(s_sub[:, m], v_sub[:, m], a_sub[:, m]) for m in range(SUBSTEPS)]
        still = still + 1 if np.all(v <= 1e-9) else 0
        if still * dt > STALL_S:
            raise Unresolved("online timing: every robot waits (a standoff)")
    else:
        raise Unresolved(f"online timing: a robot would finish after {give_up_s:.2f} s")
    s, v, a = (np.array(x).T for x in zip(*hist))
    return s, v, a


_FIELDS = ("v", "a", "j1", "t1", "t2", "t3", "j3")


def promise_at(parts, t):
    """Distance along (N,) parts at times t (N, H)."""
    return brake.Parts(*(getattr(parts, f)[:, None] for f in _FIELDS)).at(t)


def sample_online(paths, s, v, a, dt):
    """(t, positions, velocities, accelerations) of the simulated phases (N, S) on the paths."""
    t = np.arange(s.shape[1]) * dt
    return sample_phases(paths, t, lambda sel: np.stack([s[sel], v[sel], a[sel]], axis=-1))


def time_online(
    spline, grid, limits, v_max, control_dt, v0, pairs, give_up_s, deviation
) -> Reference:
    """The online reference (module docstring); Unresolved when it would finish after give_up_s, or
    when robots × decisions up to give_up_s exceed DECISIONS (its cost bound)."""
    decisions = len(v_max) * give_up_s / (SUBSTEPS * control_dt)
    if decisions > DECISIONS:
        raise Unresolved(f"{decisions:.3g} robot decisions to {give_up_s:.0f} s, over its budget")
    scale = 1.0
    for _attempt in range(4):
        paths = robot_paths(spline, grid, v_max * scale, limits.a_max * scale**2, limits.j_max * scale**3, v0)
        order = plan_order(paths, pairs)
        s, v, a = simulate(paths, order, control_dt, limits.a_max, limits.j_max, give_up_s)
        t, pos, vel, acc = sample_online(paths, s, v, a, control_dt)
        fit = max([p.fit_error for p in paths] + [0.0])
        ref = Reference.sampled(t, pos, vel, acc, control_dt, "online", deviation + fit)
        worst = max(limit_ratios(ref, v_max, limits.a_max, limits.j_max).values())
        if worst <= 1.0 + 1e-6:
            break
        scale *= worst ** (-1.0 / 3.0) * 0.98  # the path bounds are sampled: shrink and redo
    return ref
