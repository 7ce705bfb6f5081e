"""What makes the per-robot search cheaper must not change what it finds (twelfth session): a repair's
cruise scale is the one a plain bisection finds, in fewer tests, and the sweep that skips robots whose
leaders did not change rebuilds the same profiles as one that tests every robot."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from simplan import pipeline
from simplan.loaders import load_scenario
from simplan.timing import meetings
from simplan.timing import robots as R
from simplan.timing import scale_search as S
from simplan.timing.paths import PathFits
from tests.test_timing_crowdtime import _setup


def _bisection(arrival, due):
    """The repair's scale as the eleventh session found it: arrival(SCALE_MIN) first, then five halvings."""
    lo, hi = S.SCALE_MIN, 1.0
    if arrival(lo) < due:
        return None
    for _ in range(S.SCALE_BITS):
        mid = 0.5 * (lo + hi)
        if arrival(mid) >= due:
            lo = mid
        else:
            hi = mid
    return lo


@settings(max_examples=300, deadline=None)
@given(
    st.lists(st.tuples(st.floats(0.05, 1.0), st.floats(0.0, 5.0)), max_size=8),  # (scale, step): arrival
    # jumps by step where the scale falls to it (flat in between: a cruise the robot never reaches)
    st.floats(0.0, 3.0),  # the 1/f part (a cruise it does reach)
    st.floats(-1.0, 60.0),  # the release
    st.floats(-5.0, 20.0),  # the estimates t0, t1 (anything: only the guesses depend on them)
    st.floats(-5.0, 20.0),
)
def test_the_largest_scale_is_the_bisections_on_any_monotone_arrival(steps, cruise, due, t0, t1):
    """On any arrival that grows as the scale falls, with estimates as wrong as they come,
    largest_scale ends on the plain bisection's scale, testing at most twice its six scales."""

    def arrival(f):
        return 5.0 + cruise / f + sum(h for c, h in steps if f <= c)

    calls = []

    def counted(f):
        calls.append(f)
        return arrival(f)

    assert S.largest_scale(counted, due, t0, t1) == _bisection(arrival, due)
    assert len(calls) <= 2 * (S.SCALE_BITS + 1)


def _time_robots_plain(paths, c, give_up_s):
    """time_robots' Gauss-Seidel sweeps as they were before the twelfth session: every robot tested
    every sweep, no projection of the budget (the reference the sweep's shortcuts are checked with)."""
    n = len(paths)
    profiles = [R.free_profile(p) if p.q is not None else None for p in paths]
    free = list(profiles)
    fol, thr, lead, lead_s = (np.asarray(x) for x in c)
    due = np.zeros(len(fol))
    mine, led = R._indices_by(fol, n), R._indices_by(lead, n)
    lead_time = np.zeros(len(fol))
    for i in range(n):
        if len(led[i]):
            lead_time[led[i]] = profiles[i].reach(lead_s[led[i]])
    budget = R.Budget(10**6)
    for _sweep in range(60):
        changed = False
        for j in range(n):
            idx = mine[j]
            if len(idx) == 0:
                continue
            due[idx] = np.maximum(due[idx], lead_time[idx])
            if np.all(profiles[j].reach(thr[idx]) >= due[idx] - R._SLACK_S):
                continue
            profiles[j] = R.build_profile(
                paths[j], list(zip(thr[idx], due[idx])), lead_s[led[j]], give_up_s, budget, free[j]
            )
            if len(led[j]):
                lead_time[led[j]] = profiles[j].reach(lead_s[led[j]])
            changed = True
        if not changed:
            return profiles
    raise AssertionError("the plain search did not settle")


def test_the_sweeps_shortcuts_rebuild_what_testing_every_robot_rebuilds(monkeypatch):
    """On the orca-bias plans of two fields and of swap-32 (searches of 30-700 profiles, up to 6 sweeps),
    time_robots' profiles are the same floats as the plain sweeps' (every robot tested every sweep,
    each repair's scale bisected)."""
    for name in ("field-6-s0", "field-8-s3", "swap-32"):
        scenario = load_scenario(name)
        plan, _ = pipeline.make_plan(scenario, "orca-bias", seed=0)
        fitted, grid, gp, distance = _setup(plan)
        lim = scenario.limits
        paths = PathFits(fitted[2], grid).paths(np.full(plan.n_robots, lim.v_max), lim.a_max, lim.j_max, None)
        c = meetings.precedence_arrays(paths, gp, distance)
        fast = R.time_robots(paths, c, give_up_s=1e9)
        with monkeypatch.context() as m:
            m.setattr(S, "largest_scale", lambda arrival, due, t0, t1: _bisection(arrival, due))
            plain = _time_robots_plain(paths, c, 1e9)
        for a, b in zip(fast, plain):
            assert (a is None) == (b is None)
            if a is not None:
                assert a.finish == b.finish and np.array_equal(a.table.sample(np.linspace(0, a.finish, 257), a.edges[-1]),
                                                               b.table.sample(np.linspace(0, b.finish, 257), b.edges[-1])), name  # fmt: skip


def test_the_search_stops_once_its_sweep_would_spend_the_budget(monkeypatch):
    """On a crowd (e-blocks-36, prioritized-astar) the first sweep's rebuilds cost more profiles than the
    whole budget holds: the search stops when the robots still due this sweep, at the rate so far,
    would spend more than is left, before the budget is spent."""
    from tests.test_timing_crowd_cost import ROOT, _crowd

    spent = []

    class Budget(R.Budget):
        def __init__(self, profiles):
            super().__init__(profiles)
            self.start = profiles
            spent.append(self)

    monkeypatch.setattr(R, "Budget", Budget)
    plan = _crowd()
    limits = load_scenario(ROOT / "scripts/maps/scenarios/e-blocks-36.yaml").limits
    fitted, grid, gp, distance = _setup(plan)
    paths = PathFits(fitted[2], grid).paths(
        np.full(plan.n_robots, limits.v_max), limits.a_max, limits.j_max, None
    )
    c = meetings.precedence_arrays(paths, gp, distance)
    try:
        R.time_robots(paths, c, give_up_s=1e9)
        raise AssertionError("the crowd's search settled")
    except R.Unresolved as e:
        assert "would be spent" in str(e)
    budget = spent[-1]
    assert 0 < budget.start - budget.left < budget.start
