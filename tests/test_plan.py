import numpy as np
import pytest

from planners.straight import StraightPlanner
from simplan.errors import UserError
from simplan.geometry import Circle, ObstacleField
from simplan.plan import (
    Plan,
    load_plan,
    min_obstacle_clearance,
    min_pairwise_distance,
    plan_metrics,
    save_plan,
)
from simplan.scenario import builtin


def _brute_min_distance(pos, sub=200):
    """Plain reference: interpolate every segment densely and take the smallest distance."""
    best = np.inf
    s = np.linspace(0, 1, sub)[:, None]
    for t in range(pos.shape[1] - 1):
        seg = pos[:, t][:, None] + s[None] * (pos[:, t + 1] - pos[:, t])[:, None]  # (N, sub, 2)
        for i in range(len(pos)):
            for j in range(i + 1, len(pos)):
                best = min(best, np.linalg.norm(seg[i] - seg[j], axis=-1).min())
    return best


def test_min_distance_between_waypoints_matches_dense_reference():
    rng = np.random.default_rng(3)
    pos = np.cumsum(rng.normal(size=(4, 12, 2)), axis=1)
    got, (i, j), _ = min_pairwise_distance(pos)
    assert got == pytest.approx(_brute_min_distance(pos), abs=2e-3)
    assert i < j


def test_crossing_between_waypoints_is_caught():
    # two robots swap places in one step: at waypoints they are 2 m apart, mid-step they coincide
    pos = np.array([[[-1.0, 0.0], [1.0, 0.0]], [[1.0, 0.0], [-1.0, 0.0]]])
    d, pair, when = min_pairwise_distance(pos)
    assert d == pytest.approx(0.0) and pair == (0, 1) and when == pytest.approx(0.5)


def test_obstacle_clearance_between_waypoints():
    f = ObstacleField([Circle((0.0, 0.0), 0.5)])
    pos = np.array([[[-2.0, 0.0], [2.0, 0.0]]])  # both waypoints far away, the segment goes through
    assert min_obstacle_clearance(pos, f) == pytest.approx(-0.5, abs=0.02)


def test_metrics_of_straight_swap():
    s = builtin("swap-4")
    plan = StraightPlanner().plan(s)
    m = plan_metrics(plan, s)
    assert m["length_m"]["mean"] == pytest.approx(6.0)
    assert m["min_robot_distance_m"] == pytest.approx(0.0, abs=1e-9)
    assert m["goal_error_m"]["max"] == pytest.approx(0.0)
    assert m["min_obstacle_clearance_m"] is None


def test_save_load_round_trip(tmp_path):
    plan = Plan(
        np.random.default_rng(0).normal(size=(3, 7, 2)), 0.1, info={"planner": "x"}, arrays={"a": np.ones(3)}
    )
    save_plan(plan, tmp_path / "p.npz")
    back = load_plan(tmp_path / "p.npz", n_robots=3)
    assert np.array_equal(back.positions, plan.positions) and back.dt == 0.1 and back.info == {"planner": "x"}


@pytest.mark.parametrize(
    "arrays, match",
    [
        ({"positions": np.zeros((2, 5)), "dt": 0.1}, "shape"),
        ({"positions": np.full((2, 5, 2), np.nan), "dt": 0.1}, "NaN"),
        ({"positions": np.zeros((2, 5, 2)), "dt": -0.1}, "dt"),
        ({"positions": np.zeros((2, 5, 2))}, "lacks 'dt'"),
        ({"positions": np.zeros((3, 5, 2)), "dt": 0.1}, "3 robots, the scenario has 2"),
        ({"positions": np.array(["a", "b"]), "dt": 0.1}, "real numbers"),
    ],
)
def test_bad_plan_files(tmp_path, arrays, match):
    path = tmp_path / "bad.npz"
    np.savez(path, **arrays)
    with pytest.raises(UserError, match=match):
        load_plan(path, n_robots=2)


def test_unreadable_and_pickled_plan_files(tmp_path):
    junk = tmp_path / "junk.npz"
    junk.write_bytes(b"not a zip")
    with pytest.raises(UserError, match="not a readable"):
        load_plan(junk)
    pickled = tmp_path / "pickled.npz"
    np.savez(pickled, positions=np.array([{"evil": 1}], dtype=object), dt=0.1)
    with pytest.raises(UserError):
        load_plan(pickled)
