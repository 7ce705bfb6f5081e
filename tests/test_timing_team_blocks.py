"""The team phase's samples made a block of samples at a time (team.PhaseSamples) and the release
timing's batched tail bounds, merge and row assembly (release.py): the same floats as the plain
one-pass computations, written out here."""

from pathlib import Path

import numpy as np
import pytest

from simplan.plan import Plan
from simplan.scenario import Limits
from simplan.timing import paths as P
from simplan.timing import release as R
from simplan.timing import team as T
from simplan.timing.phase import derivatives, norm2d, phase_limits, worst_ratio
from simplan.timing.reference import held_at_rest

LIMITS = Limits(v_max=1.0, a_max=2.0, j_max=10.0)


def _plans():
    """A real diffusion plan (tests/data/slowed_handover.npz), a curvy 3-robot one (half circle, line,
    one that stands still) and 12 jittery random walks
    that park one after the other."""
    f = np.load(Path(__file__).parent / "data" / "slowed_handover.npz")
    t = np.linspace(0.0, 1.0, 61)[:, None]
    arc = np.c_[3 * np.cos(np.pi * t), 3 * np.sin(np.pi * t)]
    curvy = np.stack([arc, np.c_[6 * t, -6 + 0 * t], np.zeros((61, 2)) + [5.0, 5.0]])
    rng = np.random.default_rng(5)
    steps = rng.normal(0.0, 0.04, (12, 90, 2))
    steps[np.arange(90) >= 40 + 4 * np.arange(12)[:, None]] = 0.0  # robot i parks after step 40 + 4i
    walk = np.cumsum(steps, axis=1) + 3.0 * np.arange(12)[:, None, None]
    return [Plan(f["positions"], float(f["dt"])), Plan(curvy, 0.1), Plan(walk, 0.1)]


def _plain_samples(spline, table, end, dt, limits):
    """PhaseSamples in one pass: (worst ratio, positions, velocities, accelerations (N, S, 2))."""
    steps = int(np.ceil(table.duration / dt - 1e-9)) + 1
    t = np.arange(steps) * dt
    s = table.sample(t, end)
    tau, rate, acc = s[:, 0], s[:, 1:2], s[:, 2:3]
    d1, d2 = derivatives(spline, 2)
    d1, d2 = d1(tau), d2(tau)
    vel, accel = d1 * rate, d2 * rate**2 + d1 * acc
    vel[-1], accel[-1] = 0.0, 0.0
    n = spline.c.shape[1] // 2
    vel, accel = vel.reshape(steps, n, 2), accel.reshape(steps, n, 2)
    worst = worst_ratio(vel, accel, dt, limits.v_max, limits.a_max, limits.j_max, time_axis=0)
    pos = spline(tau).reshape(steps, n, 2)
    return worst, *(x.transpose(1, 0, 2) for x in (pos, vel, accel))


def _phases():
    """(spline, table, end) of the team phases of the test plans (12 stretches)."""
    out = []
    for plan in _plans():
        _, tau, spline = T.team_spline(plan)
        team = T.team_phase(plan, LIMITS, segments=12)
        out.append((team.spline, team.table, float(tau[-1])))
    return out


def _same(a, b) -> bool:
    return a == b or (np.isnan(a) and np.isnan(b))


def test_phase_samples_in_blocks_are_the_one_pass_floats(monkeypatch):
    for spline, table, end in _phases():
        want = _plain_samples(spline, table, end, 0.01, LIMITS)
        n = spline.c.shape[1] // 2
        # the largest acceleration step: a block starts right after it (the step across two blocks), and
        # blocks that do and do not divide the samples, and one block
        d = np.diff(want[3], axis=1)
        k = int(np.unravel_index(np.argmax(np.hypot(d[..., 0], d[..., 1])), d.shape[:2])[1])
        sizes = {max(16, k + 1), 16, 17, 100, 10**6}
        for size in sizes:
            monkeypatch.setattr(T, "_BLOCK_VALUES", size * 2 * n)
            got = T.PhaseSamples(spline, table, end, 0.01)
            if size == k + 1:
                assert len(got.blocks) > 1 and got.blocks[1][0] == k + 1
            assert _same(got.worst_ratio(LIMITS), want[0])
            t, pos, vel, acc = got.reference_arrays()
            assert len(t) == pos.shape[1]
            for x, y in zip((pos, vel, acc), want[1:]):
                assert x.flags.c_contiguous and np.array_equal(x, y)


def test_phase_samples_keep_nan_and_overflow_as_one_pass(monkeypatch):
    spline, table, end = _phases()[2]
    n = spline.c.shape[1] // 2
    monkeypatch.setattr(T, "_BLOCK_VALUES", 20 * 2 * n)
    for value in (np.nan, 1e200):
        bad = spline.construct_fast(spline.t, spline.c.copy(), spline.k)
        bad.c[len(bad.c) // 2, 3] = value
        want = _plain_samples(bad, table, end, 0.01, LIMITS)[0]
        assert _same(T.PhaseSamples(bad, table, end, 0.01).worst_ratio(LIMITS), want)
    # limits the team never has (a zero): worst_ratio of all the samples, as before
    zero = Limits(v_max=0.0, a_max=2.0, j_max=10.0)
    with np.errstate(divide="ignore"):
        want = _plain_samples(spline, table, end, 0.01, zero)[0]
        assert _same(T.PhaseSamples(spline, table, end, 0.01).worst_ratio(zero), want)


def test_tail_bounds_of_robots_at_once_are_each_robots_own():
    """_stretch_bounds (the released robots' columns at once, stretch_max_norm2d) against each robot's
    own spline, hypot at every point, reduceat (_Tail's plain way), from several joints."""
    plan = _plans()[2]
    _, tau, spline = T.team_spline(plan)
    ders = derivatives(spline)
    end = float(tau[-1])
    for start in (0.0, float(tau[17]), 0.37 * end, end - 0.1):
        robots = [0, 3, 4, 11] if start else list(range(12))
        got = R._stretch_bounds(ders, robots, start, end)
        for r, i in enumerate(robots):
            own = [R._robot_spline(x, i) for x in [spline, *ders]]
            plain = _plain_tail_bounds(own, start, end)
            for g, p in zip(got, plain):
                assert np.array_equal(g[:, r], p)


def _plain_tail_bounds(own, start, end):
    """A released robot's stretch bounds from its own spline (own: it and its three derivatives),
    a hypot at every one of 40 points a stretch (what _Tail made itself before _stretch_bounds)."""
    k = max(1, int(np.ceil((end - start) / R.TAIL_STRETCH_S - 1e-9)))
    fine = np.linspace(start, end, 40 * k + 1)
    norms = [norm2d(d(fine)) for d in own[1:]]
    return [np.maximum(np.maximum.reduceat(x[:-1], np.arange(0, 40 * k, 40)), x[40::40]) for x in norms]


def _plain_merge(edges, local):
    out_e, out_l = [edges[0]], [local[0]]
    for e, lim in zip(edges[1:-1], local[1:]):
        if all(min(x, y) >= P.MERGE_RATIO * max(x, y) for x, y in zip(out_l[-1], lim)):
            out_l[-1] = tuple(min(x, y) for x, y in zip(out_l[-1], lim))
        else:
            out_e.append(float(e))
            out_l.append(lim)
    out_e.append(edges[-1])
    return np.array(out_e), out_l


def test_merge_is_the_plain_merge():
    rng = np.random.default_rng(2)
    for _trial in range(300):
        k = int(rng.integers(1, 40))
        bounds = rng.choice([0.0, 0.5, 1.0, 1.2, 3.0], (3, k)) * rng.choice([1.0, 1.0, 1.3], (3, k))
        local = [phase_limits(b, 1.0, 2.0, 10.0, R.TAIL_RATE_CAP) for b in zip(*bounds)]
        edges = np.linspace(0.3, 0.3 + 0.25 * k, k + 1)
        (ge, gl), (pe, pl) = P.merge_run(edges, local), _plain_merge(edges, local)
        assert np.array_equal(ge, pe) and gl == pl and all(type(x) is float for lim in gl for x in lim)
        # limits exactly MERGE_RATIO apart (0.8 × 1.0, 1.0 × 1.25) and equal ones
        local = [tuple(x) for x in rng.choice([0.5, 0.8, 1.0, 1.25, 2.0], (k, 3)).tolist()]
        (ge, gl), (pe, pl) = P.merge_run(edges, local), _plain_merge(edges, local)
        assert np.array_equal(ge, pe) and gl == pl


def test_all_paths_in_step_merge_is_the_plain_merge():
    """paths.merge_stretches scans more than MERGE_ONE_BY_ONE paths in step (one array operation per
    stretch index, paths of different lengths padded): each path's edges and limits are the plain
    merge's (_plain_merge), floats and all; a few paths go through merge_run itself."""
    rng = np.random.default_rng(5)
    for count in (1, P.MERGE_ONE_BY_ONE, P.MERGE_ONE_BY_ONE + 1, 12):
        for _trial in range(40):
            paths = {}
            for i in range(count):
                k = int(rng.integers(1, 30))
                lims = rng.choice([0.5, 0.8, 1.0, 1.25, 2.0], (3, k)) * rng.choice([1.0, 1.0, 1.1], (3, k))
                paths[i] = (float(rng.uniform(0.1, 5.0)), tuple(lims))
            got = P.merge_stretches(paths)
            for i, (length, lims) in paths.items():
                edges = np.linspace(0.0, length, len(lims[0]) + 1)
                pe, pl = _plain_merge(edges, list(zip(*(x.tolist() for x in lims))))
                assert np.array_equal(got[i][0], pe) and got[i][1] == pl


def test_release_rows_are_held_at_rest_written_over(monkeypatch):
    """time_release's rows against held_at_rest of the team's arrays with each tail's held_at_rest
    written over it (the plain assembly), the tails recorded as they are sampled."""
    plan = _plans()[2]
    team = T.team_phase(plan, LIMITS)
    tails = {}
    timed = R._Tail.timed

    def record(self, lim, dt):
        out = timed(self, lim, dt)
        tails[len(tails)] = out
        return out

    monkeypatch.setattr(R._Tail, "timed", record)
    n = plan.n_robots
    # released at several joints (one from the start), the two first to finish on the team clock never
    release = np.linspace(0.0, float(team.edges[-1]) * 0.5, n)
    release[np.argsort(team.ref.finish_times())[:2]] = 2.0 * float(team.edges[-1])
    ref = R.time_release(team, release, np.full(n, LIMITS.v_max), LIMITS.a_max, LIMITS.j_max, 0.01)
    assert ref is not None and 0 < len(tails) < n
    released = [i for i in range(n) if np.searchsorted(team.edges, release[i] - 1e-9) < len(team.edges) - 1]
    steps = len(ref.t)
    pos, vel, acc = held_at_rest(team.ref.positions, team.ref.velocities, team.ref.accelerations, steps)
    for i, (s0, p, v, a) in zip(released, tails.values()):
        pos[i, s0:], vel[i, s0:], acc[i, s0:] = held_at_rest(p, v, a, steps - s0)
    assert steps >= len(team.ref.t)
    for got, want in zip((ref.positions, ref.velocities, ref.accelerations), (pos, vel, acc)):
        assert np.array_equal(got, want)


@pytest.mark.parametrize("lo, hi", [(0, 5), (0, 9), (3, 9), (2, 4)])
def test_put_held_is_held_at_rest(lo, hi):
    rng = np.random.default_rng(lo * 10 + hi)
    arrays = [rng.normal(size=(6, 2)) for _ in range(3)]
    out = [np.full((2, 9, 2), np.nan) for _ in range(3)]
    R._put_held(out, 1, lo, hi, arrays)
    want = held_at_rest(*arrays, max(hi - lo, 6))
    for o, w in zip(out, want):
        assert np.array_equal(o[1, lo:hi], w[: hi - lo]) and np.isnan(o[0]).all()
        assert np.isnan(o[1, :lo]).all() and np.isnan(o[1, hi:]).all()


def test_stretch_bounds_at_once_are_each_stretchs_own():
    """DerivativeNorms.stretch_bounds (prefetch, stretches made before not made again, read off the
    memo) against bounds() one stretch at a time on fresh norms (_largest), counts in any order."""
    for plan in _plans():
        _, tau, spline = T.team_spline(plan)
        t = float(tau[-1])
        edges = np.linspace(0.0, t, T.SEGMENTS + 1)
        norms, plain = T.DerivativeNorms(spline, tau, edges), T.DerivativeNorms(spline, tau, edges)

        def one_by_one(*args):
            raise AssertionError("a stretch bound made one by one")

        norms._largest = one_by_one  # (finite plans: every bound from prefetch's arrays, none made twice)
        for count in (48, 12, 192, 48, 7, 1):
            e = np.linspace(0.0, t, count + 1)
            if count == 192:  # some of its stretches made before, the others not
                norms.prefetch(e[3:9])
                norms.prefetch(e[20:22])
            assert norms.stretch_bounds(e) == [plain.bounds(a, b) for a, b in zip(e[:-1], e[1:])]
