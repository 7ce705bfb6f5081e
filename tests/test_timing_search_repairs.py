"""The per-robot search's repairs (robots.build_profile) on real paths: every release it is given is
met, and searches that used to rebuild one robot forever now settle (eleventh session)."""

import numpy as np

import simplan.timing as timing
from simplan.loaders import load_scenario
from simplan.timing import meetings
from simplan.timing import robots as R
from simplan.timing.bounds import chain_bounds, cruise_time_to_go
from simplan.timing.paths import robot_paths
from tests.test_timing_crowd_cost import ROOT, _crowd
from tests.test_timing_crowdtime import _setup


def _unmet(prof, thresholds, dues):
    """Indices of releases (threshold, due) that the profile reaches earlier than the search allows."""
    return np.flatnonzero(prof.reach(thresholds) < np.asarray(dues) - R._SLACK_S)


def test_build_profile_meets_every_release_on_a_crowds_paths():
    """e-blocks-36 (prioritized-astar): each robot's real thresholds, each release its leader's free
    arrival at the lead point delayed by a random 0-60 %: build_profile's profile reaches none of
    them early. (The tenth session's code fails this: a repair could make an earlier threshold early
    again, and a threshold up to 1 mm before an edge was repaired at the edge, which a robot
    leaving a stop reaches up to 13 ms after it.)"""
    plan = _crowd()
    limits = load_scenario(ROOT / "scripts/maps/scenarios/e-blocks-36.yaml").limits
    fitted, grid, gp, distance = _setup(plan)
    paths = robot_paths(fitted[2], grid, np.full(plan.n_robots, limits.v_max), limits.a_max, limits.j_max)
    c = meetings.precedence_arrays(paths, gp, distance)
    free = [R.free_profile(p) for p in paths]
    rng = np.random.default_rng(0)
    repaired = 0
    for j in range(plan.n_robots):
        idx = np.flatnonzero(c.fol == j)
        lead = np.array([free[i].reach([s])[0] for i, s in zip(c.lead[idx], c.lead_s[idx])])
        for _trial in range(2):
            due = lead * rng.uniform(1.0, 1.6, len(idx))
            prof = R.build_profile(paths[j], list(zip(c.thr[idx], due)), c.lead_s[c.lead == j])
            assert len(_unmet(prof, c.thr[idx], due)) == 0, f"robot {j}"
            repaired += len(_unmet(free[j], c.thr[idx], due)) > 0
    assert repaired > 36  # (not vacuous: most free profiles break some release)


def test_a_search_that_rebuilt_one_robot_forever_now_settles():
    """a-field-medium-6-r015 planned by orca-bias: the search spent its budget rebuilding the same
    robot (its repair left a release unmet); now the robots timing wins, proven, ~28 % below the
    release clock it fell back to."""
    from simplan import pipeline

    scenario = load_scenario(ROOT / "scripts/maps/scenarios/a-field-medium-6-r015.yaml")
    plan, _ = pipeline.make_plan(scenario, "orca-bias", seed=0)
    ref = timing.time_plan(plan, scenario.limits, timing="robots")
    clock = timing.time_plan(plan, scenario.limits, timing="release")
    assert ref.method == "robots" and ref.info["proof"]["ok"], ref.info["fallback"]
    assert ref.finish_times().max() < 0.8 * clock.finish_times().max()


def test_the_search_budget_stops_growing_past_32_robots(monkeypatch):
    """The budget is PROFILES_PER_ROBOT a robot up to PROFILES_MAX in all: on the 36-robot crowd
    the search spends at most PROFILES_MAX profiles."""
    made = []

    class Budget(R.Budget):
        def __init__(self, profiles):
            super().__init__(profiles)
            made.append(profiles)

    monkeypatch.setattr(R, "Budget", Budget)
    plan = _crowd()
    limits = load_scenario(ROOT / "scripts/maps/scenarios/e-blocks-36.yaml").limits
    timing.time_plan(plan, limits, timing="robots")
    assert made and max(made) == min(R.PROFILES_MAX, R.PROFILES_PER_ROBOT * plan.n_robots) < 36 * 50


def _settled_search(plan, limits):
    """time_robots on plan's paths and constraints as time_plan makes them (no give-up), and the
    arrays chain_bounds takes, from the free profiles."""
    from simplan.timing.paths import PathFits

    fitted, grid, gp, distance = _setup(plan)
    paths = PathFits(fitted[2], grid).paths(np.full(plan.n_robots, limits.v_max), limits.a_max, limits.j_max, None)
    c = meetings.precedence_arrays(paths, gp, distance)
    profiles = R.time_robots(paths, c, give_up_s=1e9)
    free = [R.free_profile(p) for p in paths]
    led = R._indices_by(c.lead, plan.n_robots)
    lead_time, rest = np.zeros(len(c.fol)), np.zeros(len(c.fol))
    for i, (k, mine) in enumerate(zip(led, R._indices_by(c.fol, plan.n_robots))):
        lead_time[k] = free[i].reach(c.lead_s[k])
        rest[mine] = cruise_time_to_go(paths[i], c.thr[mine])
    bounds = chain_bounds(paths, c.fol, c.thr, c.lead, c.lead_s, lead_time, rest, led, R._SLACK_S + R._REACH_DT)
    return profiles, free, bounds


def test_chain_bounds_never_pass_a_settled_searchs_finish_times():
    """Where the search settles (orca-bias plans of two fields and of swap-32, whose searches settle
    after 40-900 profiles), every robot's chain bound is at most its settled profile's finish: the
    bound that lets time_robots give up before building any profile never gives up on a search that
    would have settled. Not vacuous: on each plan some robot's bound is within 20 % of its finish."""
    from simplan import pipeline

    for name in ("field-6-s0", "field-8-s3", "swap-32"):
        scenario = load_scenario(name)
        plan, _ = pipeline.make_plan(scenario, "orca-bias", seed=0)
        profiles, free, bounds = _settled_search(plan, scenario.limits)
        finish = np.array([p.finish for p in profiles])
        assert np.all(bounds <= finish + 1e-9), name
        assert np.max(bounds / finish) > 0.8, name
