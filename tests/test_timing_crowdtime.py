"""The default chain's shortcuts of the tenth session against the plain computations they skip or
replace, on real plans (no timings here: scripts/bench/timing_speed.py measures the cost):
never_released_last (release.py), alone_too_slow and PathFits (robots.py, paths.py), the search's
reuse of what it solved (_pieces_again, _reach_samples) and edge_rates on Python floats."""

from functools import cache

import numpy as np
import pytest

import simplan.timing as timing
from simplan.plan import Plan
from simplan.timing import interaction_grid, meetings, proof
from simplan.timing import robots as R
from simplan.timing.paths import PathFits, robot_paths
from simplan.timing.phase import PhaseTable, edge_rates, reachable
from simplan.timing.release import never_released_last, release_points, time_release
from simplan.timing.team import team_phase, team_spline
from tests.test_timing_crowd_cost import ROOT, _crowd, _small_real_plans


@cache
def _planned(scenario: str, planner: str):
    from simplan import pipeline
    from simplan.loaders import load_scenario

    sc = load_scenario(scenario)
    return pipeline.make_plan(sc, planner, seed=0)[0], sc.limits


def _lanes(robots: int = 4, gap: float = 0.7, length: float = 6.0, steps: int = 61) -> Plan:
    """Robots side by side in lanes `gap` apart, start to end: every robot meets its neighbours until
    the very end (a plan whose robots are never released)."""
    x = np.linspace(0.0, length, steps)
    pos = np.stack([np.stack([x, np.full(steps, gap * i)], axis=-1) for i in range(robots)])
    return Plan(pos, 0.1)


def _real_plans():
    """(plan, limits): the crowd e-blocks-36 (prioritized-astar), straight swap-10 (all through one
    point), two separate swaps, c-rooms-2x2-8 (prioritized-astar, the search wins) and the lanes."""
    from simplan.loaders import load_scenario

    swap = load_scenario("swap-10").limits
    small = _small_real_plans()
    out = [(_crowd(), load_scenario(ROOT / "scripts/maps/scenarios/e-blocks-36.yaml").limits)]
    out += [(small[1], swap), (small[0], swap), (_lanes(), swap)]
    out.append(_planned(ROOT / "scripts/maps/scenarios/c-rooms-2x2-8.yaml", "prioritized-astar"))
    return out


def _setup(plan):
    fitted = team_spline(plan)
    grid, gp, distance = interaction_grid(fitted, proof.swept_min_distance(plan.positions))
    return fitted, grid, gp, distance


def test_never_released_last_only_where_time_release_gives_none():
    """Where never_released_last says so, time_release on the plain release points (from every close
    pair) is None; on the team phases of the default search, one rate and twelve stretches. Not
    vacuous: it holds on some plans and not on others."""
    said = []
    for (plan, limits), segments in [(p, s) for p in _real_plans() for s in (None, 1, 12)]:
        fitted, grid, gp, distance = _setup(plan)
        team = team_phase(plan, limits, segments=segments, fitted=fitted)
        skip = never_released_last(team, gp, grid, distance)
        points = release_points(gp, grid, distance, meetings.close_pairs(gp, distance))
        v_max = np.full(plan.n_robots, limits.v_max)
        try:
            plain = time_release(team, points, v_max, limits.a_max, limits.j_max, 0.01)
        except RuntimeError:
            plain = None
        assert plain is None or not skip
        said.append(skip)
    assert any(said) and not all(said)


def test_default_chain_the_same_without_never_released_last(monkeypatch):
    """time_plan's default gives bitwise the same reference with the shortcut as without it."""
    import simplan.timing.release as release

    for plan, limits in _real_plans():
        fast = timing.time_plan(plan, limits, timing="robots")
        monkeypatch.setattr(timing, "never_released_last", lambda *a: False)
        plain = timing.time_plan(plan, limits, timing="robots")
        monkeypatch.undo()
        _same_reference(fast, plain)
    assert release.never_released_last is never_released_last


def _same_reference(a, b):
    assert (a.method, a.info["fallback"]) == (b.method, b.info["fallback"])
    for k in ("t", "positions", "velocities", "accelerations"):
        assert np.array_equal(getattr(a, k), getattr(b, k))


def _same_path(a, b) -> bool:
    if (a.q is None) != (b.q is None):
        return False
    fields = ("length", "hold", "edges", "s_grid", "rate0", "fit_error", "series", "h")
    same = all(np.array_equal(getattr(a, f), getattr(b, f)) for f in fields) and a.lims == b.lims
    return same and (a.q is None or (np.array_equal(a.q.c, b.q.c) and np.array_equal(a.q.t, b.q.t)))


def test_path_fits_of_some_robots_are_robot_paths_own():
    """PathFits: the paths of a few robots asked for first (their groups fitted), and then of all, are
    bitwise robot_paths' (also from a velocity at the start)."""
    for plan, limits in _real_plans():
        fitted, grid, _, _ = _setup(plan)
        n = plan.n_robots
        v = np.full(n, limits.v_max)
        v0 = np.random.default_rng(n).normal(scale=0.3, size=(n, 2))
        for start in (None, v0):
            want = robot_paths(fitted[2], grid, v, limits.a_max, limits.j_max, start)
            fits = PathFits(fitted[2], grid)
            some = [i for i in (n - 1, 0, n // 2) if i < n]
            got = fits.paths(v, limits.a_max, limits.j_max, start, robots=some)
            assert all(_same_path(want[i], p) for i, p in zip(some, got))
            assert all(_same_path(w, p) for w, p in zip(want, fits.paths(v, limits.a_max, limits.j_max, start)))
            light = PathFits(fitted[2], grid).paths(v, limits.a_max, limits.j_max, start, some, sampled=False)
            for i, p in zip(some, light):  # (for profiles only: no Pieces, no fit error)
                assert p.pieces is None and (p.q is None or np.isnan(p.fit_error))
                p.fit_error, p.pieces = want[i].fit_error, want[i].pieces
                assert _same_path(want[i], p)


def test_alone_too_slow_raises_only_what_time_robots_raises_at_once(monkeypatch):
    """alone_too_slow raises only where time_robots gives up before any search (a robot alone needs
    more than the give-up time), for give-up times around the slowest robot's free finish, on teams
    of every size here (ALONE_FROM lowered); not vacuous: it raises on some and not on others."""
    monkeypatch.setattr(R, "ALONE_FROM", 2)
    raised = []
    for plan, limits in _real_plans():
        fitted, grid, gp, distance = _setup(plan)
        n = plan.n_robots
        v = np.full(n, limits.v_max)
        paths = robot_paths(fitted[2], grid, v, limits.a_max, limits.j_max)
        free = max(R.free_profile(p).finish for p in paths if p.q is not None)
        for give_up in (0.5 * free, free * (1 - 1e-12), free, 1.01 * free):
            try:
                R.alone_too_slow(PathFits(fitted[2], grid), v, limits.a_max, limits.j_max, None, give_up)
            except R.Unresolved as e:
                raised.append(True)
                with pytest.raises(R.Unresolved, match="alone"):
                    R.time_robots(paths, lambda: pytest.fail("constraints asked for"), give_up)
                assert "alone" in str(e)
            else:
                raised.append(False)
    assert any(raised) and not all(raised)


def _outcome(paths, constraints, give_up):
    try:
        profiles = R.time_robots(paths, constraints, give_up)
    except R.Unresolved as e:
        return str(e)
    return [None if p is None else (p.table._rows, p.table.duration, p.arrivals.tolist(), p.edges.tolist(),
                                    p.caps.tolist()) for p in profiles]  # fmt: skip


def test_the_search_reusing_what_it_solved_gives_the_plain_profiles(monkeypatch):
    """time_robots with _Stretches reusing the last call's rates, pieces and reach samples against
    the plain computation (reuse off): the same profiles (rows, durations, arrivals) or the same
    Unresolved, on real plans at several give-up times (searches that win, give up, spend the budget);
    and every reach sampling the search made equals PhaseTable.sample's."""
    made, wrong = [0], [0]
    plain_samples = R._reach_samples

    def checked(table, end, base=None):
        out = plain_samples(table, end, base)
        t = np.arange(0.0, table.duration + R._REACH_DT, R._REACH_DT)
        made[0] += base is not None
        wrong[0] += not (np.array_equal(out[0], t) and np.array_equal(out[1], np.maximum.accumulate(
            table.sample(t, end, rates=False))))  # fmt: skip
        return out

    won = 0
    for plan, limits in _real_plans():
        fitted, grid, gp, distance = _setup(plan)
        n = plan.n_robots
        paths = robot_paths(fitted[2], grid, np.full(n, limits.v_max), limits.a_max, limits.j_max)
        constraints = meetings.precedence_arrays(paths, gp, distance)
        free = max(R.free_profile(p).finish for p in paths if p.q is not None)
        for give_up in (1.05 * free, 2 * free):
            monkeypatch.setattr(R, "_reach_samples", checked)
            fast = _outcome(paths, constraints, give_up)
            monkeypatch.undo()
            monkeypatch.setattr(R._Stretches, "reuse", False)
            plain = _outcome(paths, constraints, give_up)
            monkeypatch.undo()
            assert fast == plain
            won += not isinstance(fast, str)
    assert won > 0 and made[0] > 100 and wrong[0] == 0


def _plain_edge_rates(caps, lengths, accs, jerks):
    """edge_rates as it was, on numpy scalars."""
    v = np.array(caps, float)
    for k in range(len(lengths)):
        if v[k + 1] > v[k]:
            v[k + 1] = reachable(v[k], 0.9 * lengths[k], accs[k], jerks[k], v[k + 1])
    for k in range(len(lengths) - 1, 0, -1):
        if v[k] > v[k + 1]:
            v[k] = reachable(v[k + 1], 0.9 * lengths[k], accs[k], jerks[k], v[k])
    return v


def test_edge_rates_and_pieces_on_python_floats_are_the_plain_ones():
    """edge_rates against its numpy-scalar loop (random stretches, rests, zero lengths), and the free
    profiles of a real crowd's paths against PhaseTable.add_hold / add_solved one piece at a time."""
    rng = np.random.default_rng(0)
    for _ in range(2000):
        n = int(rng.integers(0, 25))
        caps = rng.uniform(0, 2, n + 1) * (rng.random(n + 1) > 0.2)
        lengths = rng.uniform(0, 1, n) ** 3 * rng.choice([0.1, 1.0, 10.0])
        accs, jerks = rng.uniform(0.1, 3, n), rng.uniform(1, 20, n)
        assert np.array_equal(edge_rates(caps, lengths, accs, jerks), _plain_edge_rates(caps, lengths, accs, jerks))
    plan = _crowd()
    fitted, grid, _, _ = _setup(plan)
    for path in robot_paths(fitted[2], grid, np.full(plan.n_robots, 1.0), 2.0, 10.0)[:8]:
        prof = R.free_profile(path)
        holds = {3: 0.25, len(path.lims) - 1: 0.5}
        table, arrivals = R._pieces(path.edges, path.lims, prof.caps, 0.75, holds, None, len(path.lims))
        want, at = PhaseTable(), [0.75]
        want.add_hold(0.0, 0.75)
        v = _plain_edge_rates(prof.caps, np.diff(path.edges), *R._acc_jerk(path.lims))
        for k, lim in enumerate(path.lims):
            if k:
                want.add_hold(path.edges[k], holds.get(k, 0.0))
            want.add_solved(path.edges[k], path.edges[k + 1], v[k], v[k + 1], *lim)
            at.append(want.duration)
        assert table._rows == want._rows and table.duration == want.duration and arrivals.tolist() == at


def test_pieces_again_after_random_search_steps_equals_pieces_from_scratch():
    """_pieces_again chained over random search-like steps on real paths (a window's caps and rates
    scaled, a stop with its hold, a later start, a split stretch, a changed acceleration, repeats) and
    random piece counts: each call's table and arrivals equal _pieces' from scratch."""
    plan = _crowd()
    fitted, grid, _, _ = _setup(plan)
    rng = np.random.default_rng(1)
    checked = 0
    for path in robot_paths(fitted[2], grid, np.full(plan.n_robots, 1.0), 2.0, 10.0)[:6]:
        edges, lims = path.edges.copy(), list(path.lims)
        caps, holds, start = R.free_profile(path).caps.copy(), {}, 0.0
        last = None
        for _ in range(60):
            n = len(lims)
            step = rng.integers(6)
            a = int(rng.integers(0, n))
            b = int(rng.integers(a + 1, min(n, a + 20) + 1))
            if step == 0:  # slow a window
                f = float(rng.uniform(0.05, 1.0))
                caps = caps.copy()
                caps[a + 1 : b + 1] *= f
                lims = lims[:a] + [(r * f, x, j) for r, x, j in lims[a:b]] + lims[b:]
            elif step == 1:  # a stop and its hold
                caps = caps.copy()
                caps[b] = 0.0
                holds = {**holds, b: holds.get(b, 0.0) + float(rng.uniform(0, 2))}
            elif step == 2:
                start += float(rng.uniform(0, 1))
            elif step == 3:  # split stretch a
                s = 0.5 * (edges[a] + edges[a + 1])
                edges = np.insert(edges, a + 1, s)
                lims.insert(a + 1, lims[a])
                caps = np.insert(caps, a + 1, lims[a][0])
                holds = {(e if e <= a else e + 1): h for e, h in holds.items()}
            elif step == 4:  # another acceleration on a stretch
                r, x, j = lims[a]
                lims = lims[:a] + [(r, 0.7 * x, j)] + lims[a + 1 :]
            count = int(rng.integers(0, len(lims) + 1))
            acc_jerk = R._acc_jerk(lims)
            got, last = R._pieces_again(last, edges, lims, caps, start, holds, acc_jerk, count)
            want = R._pieces(edges, lims, caps, start, holds, acc_jerk, count)
            assert got[0]._rows == want[0]._rows and got[0].duration == want[0].duration
            assert np.array_equal(got[1], want[1])
            checked += 1
    assert checked == 360
