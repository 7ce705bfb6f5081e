"""Equivalences the faster timing relies on: each fast path gives what the plain computation gives."""

import itertools

import numpy as np
import pytest

from simplan.plan import segment_distances
from simplan.timing import proof


def _brute(pos):
    i, j = np.triu_indices(pos.shape[0], 1)
    return float(segment_distances(pos[i, :-1], pos[i, 1:], pos[j, :-1], pos[j, 1:]).min())


def _walks(seed, n=40, s=300, scale=0.03, spread=4.0):
    rng = np.random.default_rng(seed)
    return np.cumsum(rng.normal(scale=scale, size=(n, s, 2)), axis=1) + rng.uniform(-spread, spread, (n, 1, 2))


@pytest.mark.parametrize("seed", range(4))
def test_swept_min_distance_k_d_tree_path_equals_all_pairs_and_brute_force(monkeypatch, seed):
    """The k-d tree path (large teams) and the all-pairs path return the same float, and it is the
    brute-force minimum over every sample interval; also for a team that collides (minimum 0) and for
    two robots passing each other between two coarse samples."""
    cases = [_walks(seed), _walks(seed, spread=1.0)]
    t = np.linspace(0.0, 1.0, 101)[:, None]
    a = np.array([-3.0, 0.0]) + t * np.array([6.0, 0.0])
    b = np.array([0.0, -3.0]) + (t - 0.005) * np.array([0.0, 6.0])  # passes a between two samples
    cases.append(np.concatenate([np.stack([a, b]), _walks(seed, n=10, s=101) + 20.0]))
    crossing = np.linspace(-1.0, 1.0, 41)[:, None] * np.array([1.0, 0.0])
    cases.append(np.stack([crossing, -crossing, crossing[::-1] + [0.0, 3.0]]))  # two meet at the origin
    for pos in cases:
        monkeypatch.setattr(proof, "TREE_ABOVE", 10**12)
        dense = proof.swept_min_distance(pos)
        monkeypatch.setattr(proof, "TREE_ABOVE", 0)
        tree = proof.swept_min_distance(pos)
        assert tree == dense
        for guess in (0.0, -1.0, dense, 10.0, 1e6, float("nan"), float("inf")):  # only the first radius
            assert proof.swept_min_distance(pos, guess) == dense
        assert dense == pytest.approx(_brute(pos), abs=1e-12)
    assert proof.swept_min_distance(cases[-1]) == 0.0


def _crowd_walks(seed, n=64, s=400):
    """A crowd-like team: robots on a 0.7 m lattice wandering a little, a quarter of them parked with a
    jitter of 1e-7 m, one robot that passes another 0.3 m away between two samples: many pairs near
    the minimum at every mark, the minimum itself at no mark."""
    rng = np.random.default_rng(seed)
    side = int(np.ceil(np.sqrt(n)))
    lattice = 0.7 * np.stack(np.meshgrid(np.arange(side), np.arange(side)), -1).reshape(-1, 2)[:n]
    pos = lattice[:, None] + np.cumsum(rng.normal(scale=0.004, size=(n, s, 2)), axis=1)
    parked = rng.choice(n, n // 4, replace=False)
    pos[parked] = pos[parked, :1] + rng.normal(scale=1e-7, size=(len(parked), s, 2))
    pos[1] = pos[0] + np.c_[np.full(s, 0.3), (np.arange(s) - 201.37) / (s - 1)]
    return pos


@pytest.mark.parametrize("seed", range(3))
def test_swept_min_distance_on_crowds_every_block_size(monkeypatch, seed):
    """On crowd-like teams (many pairs near the minimum, parked robots) the block k-d tree path gives
    the all-pairs path's float whatever the block size (ones that do and do not divide the marks) and
    the first radius, and both are the brute-force minimum."""
    pos = _crowd_walks(seed)
    monkeypatch.setattr(proof, "TREE_ABOVE", 10**12)
    dense = proof.swept_min_distance(pos)
    assert dense == pytest.approx(_brute(pos), abs=1e-12)
    monkeypatch.setattr(proof, "TREE_ABOVE", 0)
    for block in (1, 3, 8, 50, 10**4):
        monkeypatch.setattr(proof, "BLOCK", block)
        for guess in (None, 0.0, dense, 0.7, 5.0):
            assert proof.swept_min_distance(pos, guess) == dense


def test_swept_min_distance_block_path_on_tiny_random_teams(monkeypatch):
    """The block k-d tree path on 150 tiny teams (2-6 robots, 2-40 samples: one window, fewer marks
    than a block, two robots on one path, everyone still) gives the all-pairs float for every block
    size and guess, and that is the brute-force minimum."""
    rng = np.random.default_rng(0)
    for case in range(150):
        n, s = int(rng.integers(2, 7)), int(rng.integers(2, 40))
        pos = np.cumsum(rng.normal(scale=rng.uniform(0.001, 0.3), size=(n, s, 2)), axis=1)
        pos += rng.uniform(-1, 1, (n, 1, 2))
        if case % 5 == 0:
            pos[1] = pos[0]
        if case % 5 == 1:
            pos[:] = pos[:, :1]
        monkeypatch.setattr(proof, "TREE_ABOVE", 10**12)
        dense = proof.swept_min_distance(pos)
        assert dense == pytest.approx(_brute(pos), abs=1e-12)
        monkeypatch.setattr(proof, "TREE_ABOVE", 0)
        for block in (1, 2, 8):
            monkeypatch.setattr(proof, "BLOCK", block)
            for guess in (None, 0.0, dense, 3.0, float("nan")):
                assert proof.swept_min_distance(pos, guess) == dense, (case, block, guess)


def test_window_bound_is_below_every_distance_in_the_window():
    """_window_bound against the exact segment distances of random windows: two robots wandering,
    going out and back, one parked, passing through each other; never above the true minimum."""
    rng = np.random.default_rng(3)
    worst = -np.inf
    for case in range(3000):
        k = int(rng.integers(2, 12))
        a = np.cumsum(rng.normal(scale=rng.uniform(0.001, 0.2), size=(k, 2)), axis=0)
        b = np.cumsum(rng.normal(scale=rng.uniform(0.001, 0.2), size=(k, 2)), axis=0) + rng.uniform(-1, 1, 2)
        if case % 4 == 1:
            a[k // 2 :] = a[: k - k // 2][::-1]  # goes back the way it came
        if case % 4 == 2:
            b[:] = b[0]  # parked
        if case % 4 == 3:
            b = a[::-1] + rng.normal(scale=1e-3, size=(k, 2))  # runs through a's path the other way
        ra, rb = (float(np.hypot(*np.diff(x, axis=0).T).sum()) for x in (a, b))
        d0, d1 = float(np.hypot(*(a[0] - b[0]))), float(np.hypot(*(a[-1] - b[-1])))
        bound = float(proof._window_bound(np.array(d0), np.array(d1), np.array(ra), np.array(rb)))
        exact = float(segment_distances(a[:-1], a[1:], b[:-1], b[1:]).min())
        assert bound <= exact, case
        worst = max(worst, bound - exact)
    assert worst > -1e-3  # (tight somewhere: the test is not vacuous)


def test_limit_ratios_a_few_robots_at_a_time_are_the_plain_ratios():
    """The ratios on a reference of 11 robots (not a multiple of the rows per pass), one limit for all
    and one per robot, equal the plain one-pass max_norm_ratio floats; a NaN sample stays NaN."""
    from simplan.timing.phase import max_norm_ratio
    from simplan.timing.reference import Reference

    rng = np.random.default_rng(5)
    n, s, dt = 11, 257, 0.01
    vel = rng.normal(size=(n, s, 2))
    acc = rng.normal(size=(n, s, 2))
    ref = Reference.sampled(np.arange(s) * dt, np.cumsum(vel, axis=1) * dt, vel, acc, dt, "robots", 0.0)
    for v_max in (np.full(n, 1.5), rng.uniform(0.5, 2.0, n)):
        a_max, j_max = rng.uniform(1.0, 3.0, n), np.full(n, 10.0)
        want = {
            "speed": max_norm_ratio(vel, 1, v_max),
            "acceleration": max_norm_ratio(acc, 1, a_max),
            "jerk": max_norm_ratio(np.diff(acc, axis=1), 1, j_max, dt),
        }
        got = proof._limit_ratios(ref, v_max, a_max, j_max)
        assert got == want and all(type(x) is float for x in got.values())
    acc = acc.copy()
    acc[7, 100, 0] = np.nan
    bad = Reference.sampled(ref.t, ref.positions, vel, acc, dt, "robots", 0.0)
    got = proof._limit_ratios(bad, np.full(n, 1.5), np.full(n, 2.0), np.full(n, 10.0))
    assert np.isnan(got["acceleration"]) and np.isnan(got["jerk"])
    assert not proof.prove(bad, bad.positions, 1.5, 2.0, 10.0, 0.1)["ok"]


def test_path_fits_dense_samples_in_passes_equal_one_pass(monkeypatch):
    """PathFits' dense samples and arc lengths, made a stretch of time and a few robots at a time, are
    the one-pass floats (the team spline at every dense time, hypot of the steps, cumsum along time),
    for passes that do and do not divide the samples and robots; the same paths whatever the passes."""
    from simplan.timing import interaction_grid
    from simplan.timing import paths as P
    from simplan.timing.team import team_spline

    for plan in _real_plan():
        fitted = team_spline(plan)
        spline, tau = fitted[2], interaction_grid(fitted, proof.swept_min_distance(plan.positions))[0]
        n = plan.n_robots
        dense = np.linspace(tau[0], tau[-1], 10 * (len(tau) - 1) + 1)
        raw = spline(dense)
        steps = np.hypot(np.diff(raw[:, 0::2], axis=0), np.diff(raw[:, 1::2], axis=0))
        cum = np.concatenate([np.zeros((1, n)), np.cumsum(steps, axis=0)]).T
        want = P.PathFits(spline, tau).paths(np.full(n, 1.0), 2.0, 10.0)
        for points, robots in ((1 << 18, 32), (7 * 2 * n, 1), (1000, 3)):
            monkeypatch.setattr(P, "_POINTS_PER_PASS", points)
            monkeypatch.setattr(P, "ROBOTS_PER_PASS", robots)
            fits = P.PathFits(spline, tau)
            assert np.array_equal(fits.x, raw[:, 0::2].T) and np.array_equal(fits.y, raw[:, 1::2].T)
            assert np.array_equal(fits.cum, cum) and np.array_equal(fits.lengths, cum[:, -1])
            got = fits.paths(np.full(n, 1.0), 2.0, 10.0)
            for w, p in zip(want, got):
                assert np.array_equal(w.s_grid, p.s_grid) and np.array_equal(w.hold, p.hold)
                assert w.fit_error == p.fit_error and w.lims == p.lims
                assert (w.series is None and p.series is None) or np.array_equal(w.series, p.series)


def _real_plan():
    """A real diffusion plan (two separate swaps, 4 robots; tests/data/slowed_handover.npz) and a
    curvy 3-robot one (half circle, line, a robot that does not move)."""
    from pathlib import Path

    from simplan.plan import Plan

    f = np.load(Path(__file__).parent / "data" / "slowed_handover.npz")
    t = np.linspace(0.0, 1.0, 61)[:, None]
    arc = np.c_[3 * np.cos(np.pi * t), 3 * np.sin(np.pi * t)]
    curvy = np.stack([arc, np.c_[6 * t, -6 + 0 * t], np.zeros((61, 2)) + [5.0, 5.0]])
    return [Plan(f["positions"], float(f["dt"])), Plan(curvy, 0.1)]


def test_team_smoothing_gives_each_robot_the_floats_it_gets_alone():
    """The smoothing spline solves every λ of the bisection in one block-diagonal banded system:
    each robot's coefficients are bitwise those of fitting that robot alone (its own solves)."""
    from simplan.smoothing import fit_spline

    for plan in _real_plan():
        pos = plan.positions + np.random.default_rng(0).normal(0, 0.004, plan.positions.shape)
        tau = np.arange(pos.shape[1]) * plan.dt
        team = fit_spline(pos, tau, 0.015)
        for i in range(pos.shape[0]):
            alone = fit_spline(pos[i : i + 1], tau, 0.015)
            assert np.array_equal(team.c[:, 2 * i : 2 * i + 2], alone.c)


def test_path_builder_and_derivatives_equal_the_plain_loops_on_real_plans():
    """robot_paths merges the stretches of all robots in one scan and makes q', q'', q''' with
    phase.derivatives: the same edges and limits as merging each robot on its own (the plain loop,
    written out here) and the same coefficients as BSpline.derivative. (Each robot fitted alone here:
    the batched fit of robots with equal knot counts is bounded against it in the next test.)"""
    from simplan.timing.paths import MERGE_RATIO, STRETCH_M, robot_paths
    from simplan.timing.phase import derivatives, phase_limits_many
    from simplan.timing.team import team_spline

    def plain(q, length, v, a, j):
        k = max(1, int(np.ceil(length / STRETCH_M)))
        fine = np.linspace(0.0, length, 10 * k + 1)
        nm = [np.hypot(*q.derivative(o)(fine).T) for o in (1, 2, 3)]
        b = [np.maximum(np.maximum.reduceat(x[:-1], np.arange(0, 10 * k, 10)), x[10::10]) for x in nm]
        lims = list(zip(*(x.tolist() for x in phase_limits_many(*b, v, a, j))))
        edges, out_e, out = np.linspace(0.0, length, k + 1).tolist(), [0.0], [lims[0]]
        for e, lim in zip(edges[1:-1], lims[1:]):
            if all(min(x, y) >= MERGE_RATIO * max(x, y) for x, y in zip(out[-1], lim)):
                out[-1] = tuple(min(x, y) for x, y in zip(out[-1], lim))
            else:
                out_e.append(e)
                out.append(lim)
        return np.array(out_e + [length]), out

    merged = []
    for plan in _real_plan():
        _, tau, spline = team_spline(plan)
        for d, o in zip(derivatives(spline), (1, 2, 3)):
            assert np.array_equal(d.c, spline.derivative(o).c) and np.array_equal(d.t, spline.derivative(o).t)
        grid = np.linspace(0.0, float(tau[-1]), 2 * (len(tau) - 1) + 1)
        v = np.array([1.0, 0.3, 0.8, 1.0][: plan.n_robots])
        paths = robot_paths(spline, grid, v, 2.0, 10.0, batched=False)
        assert sum(p.q is None for p in paths) == (1 if plan.n_robots == 3 else 0)
        for i, p in enumerate(paths):
            if p.q is not None:
                edges, lims = plain(p.q, p.length, v[i], 2.0, 10.0)
                assert np.array_equal(p.edges, edges) and p.lims == lims
                merged.append(len(lims) / int(np.ceil(p.length / STRETCH_M)))
    assert min(merged) < 0.1 < max(merged)  # not vacuous: runs merged, and curves that stay apart


def test_batched_path_fit_is_within_rounding_of_each_robot_alone():
    """Robots with the same knot and stretch counts share one interpolant on the knots 0..m-1 and one
    derivative evaluation (paths.py). Not bitwise the per-robot fit: the knots are the same, the
    coefficients within 1e-13 of the largest, the phase limits within 1e-9 relative, the stretch
    edges and fit errors equal up to rounding, on swap-10's straight plan (one group of ten) and the
    real plans, with per-robot speed limits."""
    from planners.straight import StraightPlanner
    from simplan.loaders import load_scenario
    from simplan.timing.paths import robot_paths
    from simplan.timing.team import team_spline

    plans = [StraightPlanner().plan(load_scenario("swap-10")), *_real_plan()]
    grouped = 0
    for plan in plans:
        _, tau, spline = team_spline(plan)
        grid = np.linspace(0.0, float(tau[-1]), 2 * (len(tau) - 1) + 1)
        v = np.linspace(0.4, 1.0, plan.n_robots)
        batched = robot_paths(spline, grid, v, 2.0, 10.0)
        alone = robot_paths(spline, grid, v, 2.0, 10.0, batched=False)
        counts = [len(p.q.t) for p in alone if p.q is not None]
        grouped += len(counts) - len(set(counts))
        for p, q in zip(batched, alone):
            assert (p.q is None) == (q.q is None)
            if q.q is None:
                continue
            assert np.array_equal(p.q.t, q.q.t) and p.length == q.length
            assert np.abs(p.q.c - q.q.c).max() <= 1e-13 * np.abs(q.q.c).max()
            h = p.length / (len(p.q.t) - 11)  # knot spacing: each derivative multiplies by at most 10/h
            for o, (dp, dq) in enumerate(zip(p.ders, q.ders), 1):
                assert np.abs(dp.c - dq.c).max() <= 1e-13 * np.abs(q.q.c).max() * (10 / h) ** o
            assert np.allclose(p.edges, q.edges, rtol=0, atol=1e-12) and len(p.lims) == len(q.lims)
            assert np.allclose(np.array(p.lims), np.array(q.lims), rtol=1e-9, atol=0)
            assert abs(p.fit_error - q.fit_error) <= 1e-12
            assert np.array_equal(p.s_grid, q.s_grid)
    assert grouped >= 9  # not vacuous: swap-10's straight robots (at least) were fitted together


def test_release_points_equal_the_maximum_over_meetings():
    """release_points reads the latest meeting per robot off flags; the plain np.maximum.at over the
    same meetings gives the same floats."""
    from simplan.timing import interaction_grid
    from simplan.timing.meetings import close_pairs
    from simplan.timing.release import release_points
    from simplan.timing.team import team_spline

    for plan in _real_plan():
        fitted = team_spline(plan)
        grid, gp, distance = interaction_grid(fitted, proof.swept_min_distance(plan.positions))
        for d in (distance, 3 * distance):
            m = close_pairs(gp, d)
            want = np.zeros(plan.n_robots)
            np.maximum.at(want, m.ri, grid[np.minimum(m.gi, m.gj)])
            np.maximum.at(want, m.rj, grid[np.minimum(m.gi, m.gj)])
            assert np.array_equal(release_points(gp, grid, d, m), want)


def test_finish_times_from_the_end_equal_testing_every_sample():
    """Reference.finish_times looks for each robot's last moving sample from the end in growing
    windows; the plain test of every sample gives the same times: robots that never move, stop at
    the start, early, mid-way, at the last sample, pass their goal and leave again, or creep (moves
    below and above the tolerance), over several lengths."""
    from simplan.timing.reference import Reference

    def plain(ref, tol):
        moved = np.linalg.norm(ref.positions - ref.positions[:, -1:], axis=-1) > tol
        moving = moved | (np.linalg.norm(ref.velocities, axis=-1) > 1e-9)
        last = np.where(moving.any(axis=1), moving.shape[1] - 1 - np.argmax(moving[:, ::-1], axis=1), -1)
        return ref.t[np.minimum(last + 1, len(ref.t) - 1)] * (last >= 0)

    rng = np.random.default_rng(3)
    for steps in (1, 2, 31, 33, 200, 3001):
        t = np.arange(steps) * 0.01
        stop = np.r_[0, 1, steps // 3, steps // 2, steps - 1, steps, rng.integers(0, steps + 1, 10)]
        n = len(stop)
        pos = np.cumsum(rng.normal(0, 0.01, (n, steps, 2)), axis=1)
        vel = rng.normal(0, 0.1, (n, steps, 2))
        for i, k in enumerate(stop):  # still from sample k on
            pos[i, k:], vel[i, k:] = pos[i, max(k - 1, 0)], 0.0
        pos[-1, steps // 2] = pos[-1, -1]  # passes its goal mid-way (and leaves again)
        pos[-2, : steps // 2] += 5e-7  # creeps below the tolerance until mid-way
        ref = Reference.sampled(t, pos, vel, np.zeros_like(vel), 0.01, "test", 0.0)
        for tol in (1e-6, 1e-3):
            assert np.array_equal(ref.finish_times(tol), plain(ref, tol))


def _norm_cases():
    """(…, 2) arrays built to trip a shortcut: near-ties of the largest norm, equal norms in different
    directions, zeros, tiny values whose squares underflow, huge ones whose squares overflow, NaN."""
    rng = np.random.default_rng(7)
    x = rng.normal(size=(301, 40, 2))
    ties = x.copy()
    ties[:, 1] = ties[:, 0] * (1 + 1e-16)  # near-ties (a few ulps) in every row
    ties[:, 2] = ties[:, 0, ::-1]  # the same norm, swapped coordinates
    zeros = np.zeros((41, 5, 2))
    angle = rng.uniform(0, 2 * np.pi, 40)  # every robot at one speed, each its own way (a cruise)
    cruise = 0.9997 * np.stack([np.cos(angle), np.sin(angle)], -1)[None] * np.ones((301, 1, 1))
    tiny = x[:41, :5] * 1e-160
    mixed = x[:41, :5].copy()
    mixed[:, 0] *= 1e-160
    huge = x[:41, :5] * 1e200
    nan = x[:41, :5].copy()
    nan[3, 2, 0] = np.nan
    return [x, ties, zeros, tiny, mixed, huge, nan, cruise]


def test_max_norm2d_and_stretch_max_equal_taking_every_hypot():
    """phase.max_norm2d and stretch_max_norm2d take hypot only near the top of each reduction; they
    give the very floats of norm2d(x).max(axis) and of the per-stretch maxima of every norm2d."""
    from simplan.timing.phase import max_norm2d, norm2d, stretch_max_norm2d

    for x in _norm_cases():
        for axis in (0, 1, None):
            assert np.array_equal(max_norm2d(x, axis), norm2d(x).max(axis=axis), equal_nan=True)
        for per in (1, 4, 10):
            y = x[: (len(x) - 1) // per * per + 1]
            nm = norm2d(y)
            want = np.maximum(np.maximum.reduceat(nm[:-1], np.arange(0, len(nm) - 1, per), axis=0), nm[per::per])
            assert np.array_equal(stretch_max_norm2d(y, per), want, equal_nan=True)
            assert np.array_equal(stretch_max_norm2d(y[:, 0], per), want[:, 0], equal_nan=True)


def _plain_path_deviation(spline, plan_positions, per_segment=8):
    """team.path_deviation before its shortcut: every hypot distance, window offset by offset."""
    from simplan.timing.phase import norm2d

    n, horizon, _ = plan_positions.shape
    tau = np.linspace(0.0, spline.t[-1], per_segment * (horizon - 1) + 1)
    pts = spline(tau).reshape(len(tau), n, 2)
    seg = np.concatenate([pts[:-1].reshape(horizon - 1, per_segment, n, 2), np.zeros((1, per_segment, n, 2))])
    seg[-1, 0] = pts[-1]
    plan_t = plan_positions.transpose(1, 0, 2)
    index = np.minimum(np.arange(horizon), horizon - 2)
    d = np.full(seg.shape[:3], np.inf)
    for offset in range(-2, 3):
        k = np.clip(index + offset, 0, horizon - 2)
        a = plan_t[k][:, None]
        ab = plan_t[k + 1][:, None] - a
        rel = seg - a
        ll = ab[..., 0] * ab[..., 0] + ab[..., 1] * ab[..., 1]
        dot = rel[..., 0] * ab[..., 0] + rel[..., 1] * ab[..., 1]
        u = np.clip(dot / np.where(ll > 0, ll, 1.0), 0.0, 1.0)
        np.minimum(d, norm2d(rel - u[..., None] * ab), out=d)
    return float(max(d[:-1].max(), d[-1, :1].max()))


def test_path_deviation_and_waypoint_errors_equal_the_plain_computations():
    """path_deviation takes hypot only where the sum of squares comes near the largest deviation, and
    the smoothing's waypoint error takes one root per robot: the same floats as the plain ways, on
    real, noisy, straight and coarse plans (and a plan with a NaN: the plain way's NaN)."""
    from planners.straight import StraightPlanner
    from simplan.loaders import load_scenario
    from simplan.plan import Plan
    from simplan.timing.team import path_deviation, team_spline

    straight = StraightPlanner().plan(load_scenario("swap-10"))
    plans = [straight, *_real_plan()]
    rng = np.random.default_rng(5)
    plans += [Plan(p.positions + rng.normal(0, 0.01, p.positions.shape), p.dt) for p in plans]
    plans.append(Plan(straight.positions[:, ::8], 0.8))  # densified before the fit
    plans.append(Plan(straight.positions[:1, [0, -1]], 8.7))  # fewer samples than the first pick
    zigzag = np.zeros((2, 30, 2))
    zigzag[:, :, 0] = np.arange(30) * 0.1
    zigzag[0, 1::2, 1], zigzag[1, ::3, 1] = 0.3, -0.2  # corners: the nearest segment is a neighbour
    plans.append(Plan(zigzag, 0.1))
    for plan in plans:
        spline = team_spline(plan)[2]
        assert path_deviation(spline, plan.positions) == _plain_path_deviation(spline, plan.positions)
    broken = plans[1].positions.copy()
    broken[1, 3, 0] = np.nan
    spline = team_spline(plans[1])[2]
    assert np.isnan(path_deviation(spline, broken)) and np.isnan(_plain_path_deviation(spline, broken))
    e = rng.normal(size=(50, 7, 2)) * np.array([1e-3, 1.0, 1e5, 1e-150, 0, 3, 1])[None, :, None]
    want = np.linalg.norm(e, axis=-1).max(axis=0)
    assert np.array_equal(np.sqrt((e[..., 0] * e[..., 0] + e[..., 1] * e[..., 1]).max(axis=0)), want)


def test_team_phase_samples_the_varied_phase_only_where_it_can_be_faster(monkeypatch):
    """team._fastest_phase skips sampling a phase of several stretches when its unshrunk duration is
    later than the best sampled end: the same phase, edges and samples as the plain rule (sample every
    candidate, keep the earliest end, ties to the earlier candidate), on a straight plan (the one-rate
    and varied phases tie) and real plans, with the default search and the fixed 12-stretch clock; and
    it was skipped there (not vacuous)."""
    from planners.straight import StraightPlanner
    from simplan.loaders import load_scenario
    from simplan.timing import team

    def plain(spline, candidates, rate0, dt, limits):
        got = [team._time_pieces(spline, e, lims, rate0, dt, limits) for e, lims in candidates]
        end, k = min((g[0][-1], k) for k, g in enumerate(got) if g is not None)
        return got[k], candidates[k][0]

    sampled = []
    real = team._time_pieces

    def counting(*args, sample=True, **kw):
        sampled.append(sample and len(args[1]) > 2)
        return real(*args, sample=sample, **kw)

    limits = load_scenario("swap-10").limits
    skipped = 0
    for plan, segments in itertools.product([StraightPlanner().plan(load_scenario("swap-10")), *_real_plan()],
                                            (None, team.SEGMENTS)):  # fmt: skip
        got = {}
        for name, rule in (("plain", plain), ("fast", team._fastest_phase)):
            monkeypatch.setattr(team, "_fastest_phase", rule)
            monkeypatch.setattr(team, "_time_pieces", counting)
            sampled.clear()
            phase = team.team_phase(plan, limits, segments=segments)
            monkeypatch.undo()
            got[name] = (phase, any(sampled))
        (a, _), (b, varied_sampled) = got["plain"], got["fast"]
        assert np.array_equal(a.edges, b.edges) and np.array_equal(a.ref.t, b.ref.t)
        for x, y in zip((a.ref.positions, a.ref.velocities, a.ref.accelerations),
                        (b.ref.positions, b.ref.velocities, b.ref.accelerations)):  # fmt: skip
            assert np.array_equal(x, y)
        skipped += not varied_sampled
    assert skipped >= 1


def test_power_series_paths_are_within_rounding_of_bsplines():
    """pieces.Pieces evaluates every robot's re-fitted path, q' and q'' from per-interval power series
    in one pass: within 1e-12 (relative to the largest value) of BSpline's de Boor evaluation, on
    real plans batched and alone, swap-10 straight, at random arc lengths and both ends; and the fit
    error robot_paths reports is the plain one (q against the dense samples that advance) within
    1e-12 m."""
    from planners.straight import StraightPlanner
    from simplan.loaders import load_scenario
    from simplan.timing.paths import pieces_of, robot_paths
    from simplan.timing.phase import max_norm2d, norm2d
    from simplan.timing.team import team_spline

    rng = np.random.default_rng(3)
    plans = [StraightPlanner().plan(load_scenario("swap-10")), *_real_plan()]
    checked = 0
    for plan, batched in [(p, b) for p in plans for b in (True, False)]:
        _, tau, spline = team_spline(plan)
        grid = np.linspace(0.0, float(tau[-1]), 2 * (len(tau) - 1) + 1)
        paths = robot_paths(spline, grid, np.full(plan.n_robots, 1.0), 2.0, 10.0, batched=batched)
        rows, pieces = pieces_of(paths)
        lengths = np.array([paths[i].length for i in rows])
        s = np.sort(rng.uniform(0, 1, (len(rows), 500)), axis=1) * lengths[:, None]
        s[:, 0], s[:, -1] = 0.0, lengths
        got = pieces(np.arange(len(rows)), s, 3)
        for k, i in enumerate(rows):
            want = [paths[i].q(s[k]), paths[i].ders[0](s[k]), paths[i].ders[1](s[k])]
            for g, w in zip(got, want):
                assert np.abs(g[k] - w).max() <= 1e-12 * max(1.0, np.abs(w).max())
            checked += 1
        n = plan.n_robots
        dense = np.linspace(grid[0], grid[-1], 10 * (len(grid) - 1) + 1)
        pts = spline(dense).reshape(len(dense), n, 2).transpose(1, 0, 2)
        cum = np.concatenate([np.zeros((n, 1)), np.cumsum(norm2d(np.diff(pts, axis=1)), 1)], axis=1)
        for i in rows:
            keep = np.r_[True, np.diff(cum[i]) > 1e-12]
            plain = float(max_norm2d(paths[i].q(cum[i, keep]) - pts[i, keep]))
            assert abs(paths[i].fit_error - plain) <= 1e-12
    assert checked >= 20


def test_derivative_bounds_equal_every_hypot_on_the_grid():
    """team.DerivativeNorms keeps each grid point's largest x² + y² and takes hypot only at the grid
    points near a stretch's top: the very floats of the plain bound (every hypot at every grid point
    and robot, the largest over the stretch), per stretch and over the whole plan, on straight (every
    robot at one speed), real and noisy plans, and NaN where a value is NaN."""
    from planners.straight import StraightPlanner
    from simplan.loaders import load_scenario
    from simplan.plan import Plan
    from simplan.timing.phase import derivatives, norm2d
    from simplan.timing.team import DerivativeNorms, team_spline

    plans = [StraightPlanner().plan(load_scenario("swap-10")), *_real_plan()]
    rng = np.random.default_rng(11)
    plans += [Plan(p.positions + rng.normal(0, 0.01, p.positions.shape), p.dt) for p in plans]
    for plan in plans:
        _, tau, spline = team_spline(plan)
        edges = np.linspace(0.0, float(tau[-1]), 13)
        norms = DerivativeNorms(spline, tau, edges)
        n = plan.n_robots
        plain = [norm2d(d(norms.grid).reshape(len(norms.grid), n, 2)).max(axis=1) for d in derivatives(spline)]
        for a, b in [*zip(edges[:-1], edges[1:]), (tau[0], tau[-1])]:
            lo, hi = np.searchsorted(norms.grid, [a - 1e-9, b + 1e-9])
            assert norms.bounds(a, b) == tuple(float(x[lo:hi].max()) for x in plain)
    broken = DerivativeNorms(spline, tau, edges)
    broken.sq[1][5] = np.nan  # as if a value were NaN: the plain way, which gives NaN
    broken.ders[1] = type(spline).construct_fast(spline.t, spline.c * np.nan, spline.k)
    assert np.isnan(broken.bounds(tau[0], tau[-1])[1])


def test_paths_sampled_later_are_the_paths_sampled_at_once():
    """time_plan's per-robot timing fits its paths without the Pieces and fit errors (sampled=False)
    and adds them only where the search settles (PathFits.sampled): the same fit errors and the same
    samples of every robot as paths() made at once, the static robot untouched."""
    from simplan.timing.paths import PathFits
    from simplan.timing.team import team_spline

    for plan in _real_plan():
        _, tau, spline = team_spline(plan)
        grid = np.linspace(0.0, float(tau[-1]), 2 * (len(tau) - 1) + 1)
        v = np.full(plan.n_robots, 1.0)
        at_once = PathFits(spline, grid).paths(v, 2.0, 10.0)
        fits = PathFits(spline, grid)
        bare = fits.paths(v, 2.0, 10.0, sampled=False)
        assert all(np.isnan(p.fit_error) for p in bare if p.q is not None)
        later = fits.sampled(bare)
        assert fits.sampled(bare)[0].pieces[0] is later[0].pieces[0]  # (made once)
        for a, b in zip(at_once, later):
            assert (a.q is None) == (b.q is None) and a.fit_error == b.fit_error
            if a.q is not None:
                s = np.linspace(0.0, a.length, 97)
                pa, pb = a.pieces[0](np.array([a.pieces[1]]), s[None])[0], b.pieces[0](np.array([b.pieces[1]]), s[None])[0]
                assert np.array_equal(pa, pb) and 0.0 < b.fit_error < 0.02
