"""The team clock's candidate search (team.py): from rest and with no segment count given, the team phase
is the fastest of one rate and 12/48/192 stretches at two acceleration shares; checked against sampling
every candidate in full (the plain reference), and never slower than the fixed 12-stretch clock."""

import numpy as np
import pytest

from simplan import pipeline
from simplan.loaders import load_scenario
from simplan.plan import Plan
from simplan.scenario import Limits
from simplan.timing import time_plan
from simplan.timing.team import (
    ACC_SHARES,
    SEGMENT_CHOICES,
    SEGMENT_GROWTH,
    SEGMENTS,
    DerivativeNorms,
    _candidates,
    _fastest_phase,
    _time_pieces,
    team_phase,
    team_spline,
)

LIMITS = Limits(v_max=1.0, a_max=2.0, j_max=10.0)


def staggered_corners(robots: int = 4, seconds: float = 24.0, dt: float = 0.1) -> Plan:
    """Robots 3 m apart, each straight along x at 0.5 m/s except for one sharp 90° corner, at a different
    time for each: with one rate per twelfth of the plan, every corner slows the whole team's twelfth."""
    t = np.arange(0.0, seconds + 1e-9, dt)
    paths = []
    for i in range(robots):
        turn = seconds * (i + 1) / (robots + 1)
        x = np.where(t < turn, 0.5 * t, 0.5 * turn)
        y = 3.0 * i + np.where(t < turn, 0.0, 0.5 * (t - turn))
        paths.append(np.stack([x, y], -1))
    return Plan(np.stack(paths), dt)


@pytest.fixture(scope="module")
def orca_field_plan():
    scenario = load_scenario("field-8-s2")
    plan, _ = pipeline.make_plan(scenario, "orca-bias", seed=0)
    return plan, scenario.limits


def test_the_search_picks_what_sampling_every_candidate_in_full_picks(orca_field_plan):
    for plan, limits in [(staggered_corners(), LIMITS), orca_field_plan]:
        positions, tau, spline = team_spline(plan)
        edges = np.linspace(0.0, float(tau[-1]), SEGMENTS + 1)
        counts = [SEGMENTS * SEGMENT_GROWTH**k for k in range(SEGMENT_CHOICES)]
        candidates = _candidates(DerivativeNorms(spline, tau, edges), float(tau[-1]), counts, ACC_SHARES, limits)
        assert len(candidates) == 8  # one rate and 12 / 48 / 192 stretches, at two shares
        full = [_time_pieces(spline, e, lims, 0.0, 0.01, limits) for e, lims in candidates]
        end, k = min((got[0][-1], k) for k, got in enumerate(full) if got is not None)
        got, got_edges = _fastest_phase(spline, candidates, 0.0, 0.01, limits)
        assert got[0][-1] == end and np.array_equal(got_edges, candidates[k][0])
        ref = team_phase(plan, limits).ref
        assert ref.finish_times().max() == pytest.approx(end, abs=1e-9)


def test_never_slower_than_the_fixed_clock_proven_and_faster_where_one_robot_sets_a_twelfth(orca_field_plan):
    for plan, limits, faster in [(staggered_corners(), LIMITS, 0.9), (*orca_field_plan, 0.85)]:
        fixed = time_plan(plan, limits, timing="team", segments=SEGMENTS)
        searched = time_plan(plan, limits, timing="team")
        assert fixed.info["proof"]["ok"] and searched.info["proof"]["ok"]
        assert max(searched.info["proof"]["limit_ratios"].values()) <= 1.0 + 1e-3
        # measured: 0.85 (corners) and 0.77 (orca-bias on field-8-s2) of the fixed clock's makespan
        assert searched.finish_times().max() < faster * fixed.finish_times().max()


def test_a_hand_over_in_motion_keeps_the_fixed_timing():
    plan = staggered_corners(robots=2)
    v0 = np.array([[0.3, 0.0], [0.3, 0.0]])
    a = time_plan(plan, LIMITS, timing="team", initial_velocity=v0)
    b = time_plan(plan, LIMITS, timing="team", initial_velocity=v0, segments=SEGMENTS)
    assert np.array_equal(a.positions, b.positions) and np.array_equal(a.t, b.t)


@pytest.mark.parametrize(
    "option, value",
    [("segments", 2.5), ("segments", 0), ("segments", True), ("segments", 10**9), ("segments", "12"),
     ("control_dt", 1e-9), ("control_dt", float("nan")), ("waypoint_tolerance", -1.0)],
)  # fmt: skip
def test_bad_timing_options_are_one_line_errors_not_allocations(option, value):
    from simplan.errors import UserError

    with pytest.raises(UserError, match=option):
        time_plan(staggered_corners(robots=2), LIMITS, timing="team", **{option: value})
