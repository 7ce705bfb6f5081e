"""Timing with real ruckig: 2D-norm limits on the samples, waypoints kept, one team clock."""

import numpy as np
import pytest

from planners.straight import StraightPlanner
from simplan.loaders import load_scenario
from simplan.plan import Plan
from simplan.scenario import Limits
from simplan.timing import time_plan

LIMITS = Limits(v_max=1.0, a_max=2.0, j_max=10.0)


def measured(ref):
    """Largest 2D speed, acceleration and finite-difference jerk over all robots and samples."""
    v = np.linalg.norm(ref.velocities, axis=-1).max()
    a = np.linalg.norm(ref.accelerations, axis=-1).max()
    j = (np.linalg.norm(np.diff(ref.accelerations, axis=1), axis=-1) / ref.control_dt).max()
    return v, a, j


def assert_within_limits(ref, limits=LIMITS, tol=1e-3):
    v, a, j = measured(ref)
    assert v <= limits.v_max * (1 + tol), f"speed {v}"
    assert a <= limits.a_max * (1 + tol), f"acceleration {a}"
    assert j <= limits.j_max * (1 + tol), f"jerk {j}"


def waypoint_misses(ref, plan):
    """For every planned waypoint, the distance to the nearest reference sample; (N, T)."""
    d = np.linalg.norm(plan.positions[:, :, None] - ref.positions[:, None], axis=-1)
    return d.min(axis=2)


def wavy_plan(speed=0.5, noise=0.0, seconds=8.0, dt=0.1, seed=0):
    """Two robots on smooth S-curves (plus optional waypoint jitter), `speed` m/s along x."""
    t = np.arange(0.0, seconds + 1e-9, dt)
    x = -2.0 + speed * t
    paths = [np.stack([x, 0.6 * np.sin(0.8 * t)], -1), np.stack([x, 2.0 + 0.4 * np.sin(1.3 * t)], -1)]
    pos = np.stack(paths)
    pos[:, 1:-1] += np.random.default_rng(seed).normal(0.0, noise, pos[:, 1:-1].shape)
    return Plan(pos, dt)


def fraction_along(ref, plan):
    """How far along its straight start→goal segment each robot is, (N, S), in [0, 1]."""
    start, goal = plan.positions[:, :1], plan.positions[:, -1:]
    seg = goal - start
    return ((ref.positions - start) * seg).sum(-1) / (seg * seg).sum(-1)


def test_straight_swap_keeps_2d_norm_limits_exactly_at_the_limit():
    # Diagonal robots: per-axis ruckig limits would let the 2D speed reach √2·v_max.
    scenario = load_scenario("swap-8")
    plan = StraightPlanner().plan(scenario)
    ref = time_plan(plan, scenario.limits)
    assert_within_limits(ref)
    v, a, j = measured(ref)
    assert v > 0.99 and a > 1.9  # uses the limits, does not just crawl
    assert ref.stretch == 1.0
    assert ref.max_path_deviation_m < 1e-6


@pytest.mark.parametrize("speed", [0.5, 2.0, 4.0])
@pytest.mark.parametrize("noise", [0.0, 0.004])
def test_curvy_and_jittery_plans_keep_2d_norm_limits(speed, noise):
    ref = time_plan(wavy_plan(speed=speed, noise=noise), LIMITS)
    assert_within_limits(ref)
    assert np.isfinite(ref.positions).all()


@pytest.mark.parametrize("noise", [0.0, 0.003])
def test_feasible_plan_passes_within_2cm_of_every_waypoint(noise):
    plan = wavy_plan(speed=0.5, noise=noise)
    ref = time_plan(plan, LIMITS)
    assert waypoint_misses(ref, plan).max() <= 0.02
    assert ref.max_path_deviation_m <= 0.02
    # jitter is smoothed, not obeyed: it must not slow the team down much
    assert ref.stretch < 1.3


def test_starts_and_ends_at_rest_on_the_plan_ends():
    plan = wavy_plan(speed=0.8, noise=0.003)
    ref = time_plan(plan, LIMITS)
    np.testing.assert_allclose(ref.positions[:, 0], plan.positions[:, 0], atol=1e-9)
    np.testing.assert_allclose(ref.positions[:, -1], plan.positions[:, -1], atol=1e-6)
    for arr in (ref.velocities, ref.accelerations):
        assert np.abs(arr[:, 0]).max() < 1e-9 and np.abs(arr[:, -1]).max() < 1e-9
    np.testing.assert_allclose(np.diff(ref.t), ref.control_dt)
    assert ref.t[0] == 0.0 and ref.t[-1] >= ref.duration_s - 1e-9


def test_stretch_is_one_when_the_plan_is_slow_enough():
    slow = Plan(np.stack([np.linspace([0, 0], [3, 0], 61)]), 0.1)  # 0.5 m/s for 6 s
    ref = time_plan(slow, LIMITS)
    assert ref.stretch == 1.0
    # only the ramps at both ends add time: at most ~2·(v/a + a/j) = 0.7 s here
    assert slow.seconds < ref.duration_s < slow.seconds + 0.7


def test_too_fast_plan_is_stretched_by_the_speed_ratio():
    fast = Plan(np.stack([np.linspace([0, 0], [6, 6], 31)]), 0.1)  # √72 m in 3 s ≈ 2.83 m/s
    ref = time_plan(fast, LIMITS)
    assert ref.stretch == pytest.approx(np.sqrt(72) / 3, rel=0.01)
    assert_within_limits(ref)


def test_one_clock_when_one_robot_is_much_faster():
    # Same schedule, robot 0 covers 8 m (2 m/s: too fast), robot 1 covers 1 m (0.25 m/s).
    t = np.linspace(0.0, 1.0, 41)[:, None]
    pos = np.stack([[-4, 0] + t * [8, 0], [0, 3] + t * [0, 1]])
    plan = Plan(pos, 0.1)
    ref = time_plan(plan, LIMITS)
    assert ref.stretch >= 2.0 - 1e-6
    frac = fraction_along(ref, plan)
    # the slow robot is slowed down with the fast one: both always equally far along their paths
    assert np.abs(frac[0] - frac[1]).max() < 0.005
    assert_within_limits(ref)
    # and independent per-robot timing would not satisfy this: robot 1 alone finishes much earlier
    alone = time_plan(Plan(pos[1:], 0.1), LIMITS)
    assert alone.duration_s < 0.6 * ref.duration_s


def test_static_robot_stays_put():
    pos = np.stack([np.linspace([0, 0], [2, 0], 21), np.tile([5.0, 5.0], (21, 1))])
    ref = time_plan(Plan(pos, 0.1), LIMITS)
    assert np.abs(ref.positions[1] - [5.0, 5.0]).max() < 1e-9
    assert np.abs(ref.velocities[1]).max() < 1e-9
    nobody = time_plan(Plan(np.zeros((2, 5, 2)) + [[[0, 0]], [[1, 1]]], 0.1), LIMITS)
    assert np.isfinite(nobody.positions).all() and nobody.stretch == 1.0


def test_initial_velocity_hands_over_without_stopping():
    scenario = load_scenario("swap-4")
    plan = StraightPlanner().plan(scenario)
    direction = (scenario.goals - scenario.starts) / np.linalg.norm(scenario.goals - scenario.starts, axis=1)[
        :, None
    ]
    v0 = 0.6 * direction
    ref = time_plan(plan, scenario.limits, initial_velocity=v0)
    np.testing.assert_allclose(ref.velocities[:, 0], v0, atol=1e-6)
    assert_within_limits(ref)
    rest = time_plan(plan, scenario.limits)
    assert ref.duration_s < rest.duration_s  # it did not stop first


def test_sample_interpolates_and_holds_at_the_ends():
    ref = time_plan(wavy_plan(), LIMITS)
    p, v, a = ref.sample(-1.0)
    np.testing.assert_array_equal(p, ref.positions[:, 0])
    p, v, a = ref.sample(ref.t[-1] + 10.0)
    np.testing.assert_array_equal(p, ref.positions[:, -1])
    assert not v.any() and not a.any()
    k = len(ref.t) // 2
    p, _, _ = ref.sample((ref.t[k] + ref.t[k + 1]) / 2)
    np.testing.assert_allclose(p, (ref.positions[:, k] + ref.positions[:, k + 1]) / 2)
    assert p.shape == (2, 2)


def test_per_stretch_rates_keep_limits_path_and_are_never_slower():
    # a path that is gentle for most of its length and sharp in one place: one global rate would crawl
    t = np.linspace(0, 1, 61)
    x = 6.0 * t
    y = 0.6 * np.exp(-(((t - 0.8) / 0.03) ** 2))
    plan = Plan(positions=np.stack([x, y], axis=-1)[None], dt=0.1)
    one = time_plan(plan, LIMITS, segments=1)
    many = time_plan(plan, LIMITS)
    assert_within_limits(many)
    assert many.duration_s < 0.9 * one.duration_s
    assert waypoint_misses(many, plan).max() <= 0.02
