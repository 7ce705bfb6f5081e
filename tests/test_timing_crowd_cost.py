"""The default chain's crowd shortcuts against the plain computations they replace (no timings here:
scripts/bench/crowd_timing_cost.py measures the cost)."""

from functools import cache
from pathlib import Path

import numpy as np
import pytest

from simplan.plan import Plan
from simplan.timing import interaction_grid, proof
from simplan.timing.meetings import Records, close_pairs, meeting_records, precedence_arrays
from simplan.timing.release import release_points
from simplan.timing.team import team_spline

ROOT = Path(__file__).resolve().parents[1]


def _plain_records(grid_positions, distance) -> Records:
    """The Records straight from every close pair: per (follower, leader), the meetings in (follower
    time, leader time) order whose leader time beats every earlier one; last: max of min(gi, gj)."""
    n, g, _ = grid_positions.shape
    ri, gi, rj, gj = close_pairs(grid_positions, distance)
    last = np.full(n, -1)
    np.maximum.at(last, ri, np.minimum(gi, gj))
    np.maximum.at(last, rj, np.minimum(gi, gj))
    out = []
    keep = gi != gj
    lead = np.where(gi < gj, ri, rj)[keep]
    fol = np.where(gi < gj, rj, ri)[keep]
    lead_g, fol_g = np.minimum(gi, gj)[keep], np.maximum(gi, gj)[keep]
    for f, ld in sorted(set(zip(fol.tolist(), lead.tolist()))):
        sel = (fol == f) & (lead == ld)
        best = -1
        for b, a in sorted(zip(fol_g[sel].tolist(), lead_g[sel].tolist())):
            if a > best:
                out.append((f, b, ld, a))
                best = a
    cols = np.array(out, np.int64).reshape(-1, 4).T
    return Records(*cols, last)


def _same(got: Records, want: Records) -> bool:
    return all(np.array_equal(x, y) for x, y in zip(got, want))


@cache
def _crowd():
    """e-blocks-36 planned by prioritized-astar (36 robots, ~1 s): a real crowd, 58 k records."""
    from simplan import pipeline
    from simplan.loaders import load_scenario

    scenario = load_scenario(ROOT / "scripts/maps/scenarios/e-blocks-36.yaml")
    plan, _ = pipeline.make_plan(scenario, "prioritized-astar")
    return plan


def _grid(plan):
    fitted = team_spline(plan)
    return interaction_grid(fitted, proof.swept_min_distance(plan.positions))


def _small_real_plans():
    f = np.load(ROOT / "tests" / "data" / "slowed_handover.npz")
    from planners.straight import StraightPlanner
    from simplan.loaders import load_scenario

    straight = StraightPlanner().plan(load_scenario("swap-10"))  # all meet at the centre at once
    return [Plan(f["positions"], float(f["dt"])), straight]


@pytest.mark.parametrize("chunk", [1, 3, 8, None])
def test_meeting_records_equal_the_plain_records_on_small_real_plans(chunk):
    """Two real plans (two separate swaps; straight swap-10, every robot through one point at one
    time), three distances, chunk sizes that do and do not divide the grid (padding)."""
    for plan in _small_real_plans():
        _, gp, distance = _grid(plan)
        for d in (0.5 * distance, distance, 3 * distance):
            want = _plain_records(gp, d)
            assert len(want.fol) > 0 or d < distance  # (not vacuous)
            assert _same(meeting_records(gp, d, chunk), want)


def test_meeting_records_equal_the_plain_records_on_a_crowd():
    """On e-blocks-36 (prioritized-astar): the same records, dtype and order as precedence_arrays'
    plain path from every close pair, and the same release points (as floats)."""
    from simplan.timing.paths import robot_paths

    plan = _crowd()
    grid, gp, distance = _grid(plan)
    n = plan.n_robots
    paths = robot_paths(team_spline(plan)[2], grid, np.full(n, 1.0), 2.0, 10.0)
    pairs = close_pairs(gp, distance)
    fast = meeting_records(gp, distance)
    plain = precedence_arrays(paths, gp, distance, pairs)
    assert len(plain.fol) > 10_000 and len(pairs.ri) > 20 * len(plain.fol)  # a crowd: pairs ≫ records
    got = precedence_arrays(paths, gp, distance, fast)
    for x, y in zip(got, plain):
        assert x.dtype == y.dtype and np.array_equal(x, y)
    assert np.array_equal(release_points(gp, grid, distance, fast), release_points(gp, grid, distance, pairs))
    assert np.array_equal(precedence_arrays(paths, gp, distance).thr, plain.thr)  # the default: the records


@pytest.mark.parametrize("seed", range(3))
def test_meeting_records_on_random_walks_and_edge_cases(seed):
    """Random walks (robots that wander, meet, stand still), against the plain records; and a lone
    robot, no distance, robots that never meet; chunks that do not divide the grid."""
    rng = np.random.default_rng(seed)
    n, g = 7, 45 + seed
    walks = np.cumsum(rng.normal(scale=0.08, size=(n, g, 2)), axis=1) + rng.uniform(-1, 1, (n, 1, 2))
    walks[0, 10:30] = walks[0, 10]  # one robot waits a while
    walks[1] = walks[1, :1]  # one never moves
    walks[3, -3:] = walks[2, -1] + 0.1  # two end side by side (the last samples meet: padding matters)
    for chunk in (1, 2, 5, 8, 64):
        for d in (0.2, 0.7):
            assert _same(meeting_records(walks, d, chunk), _plain_records(walks, d))
    none = meeting_records(walks[:1], 0.7)
    assert len(none.fol) == 0 and np.array_equal(none.last, [-1])
    assert len(meeting_records(walks, 0.0).fol) == 0
    far = walks + np.arange(n)[:, None, None] * 100.0
    rec = meeting_records(far, 0.7)
    assert len(rec.fol) == 0 and np.all(rec.last == -1)


def test_default_chain_gives_the_same_reference_with_the_plain_pairs(monkeypatch):
    """time_plan's default (robots) on a real plan where the per-robot search wins, and on one where
    it falls back: bitwise the same reference when release and precedence read every close pair."""
    import simplan.timing as timing
    from simplan import pipeline
    from simplan.loaders import load_scenario

    sc = load_scenario(ROOT / "scripts/maps/scenarios/c-rooms-2x2-8.yaml")
    plans = [(pipeline.make_plan(sc, "prioritized-astar")[0], sc.limits)]
    plans.append((_small_real_plans()[1], load_scenario("swap-10").limits))
    for plan, limits in plans:
        fast = timing.time_plan(plan, limits, timing="robots")
        monkeypatch.setattr(timing, "meeting_records", close_pairs)  # Meetings: the plain paths
        plain = timing.time_plan(plan, limits, timing="robots")
        monkeypatch.undo()
        assert (fast.method, fast.info["fallback"]) == (plain.method, plain.info["fallback"])
        for k in ("t", "positions", "velocities", "accelerations"):
            assert np.array_equal(getattr(fast, k), getattr(plain, k))


def test_meeting_records_on_many_small_random_walks():
    """40 small random plans (2-9 robots, 1-70 samples) against the plain records: robots that park
    with a jitter far below the distance, two that pass one point at the same sample, a robot that
    retraces its path; chunk sizes 1 to 9, 16 and 32, distances around the walks' spread."""
    rng = np.random.default_rng(15)
    for case in range(40):
        n, g = int(rng.integers(2, 10)), int(rng.integers(1, 71))
        walks = np.cumsum(rng.normal(scale=0.1, size=(n, g, 2)), axis=1) + rng.uniform(-0.8, 0.8, (n, 1, 2))
        if g > 4:
            lo = int(rng.integers(0, g - 2))
            walks[0, lo:] = walks[0, lo] + rng.normal(scale=1e-7, size=(g - lo, 2))  # parks, jittering
            at = int(rng.integers(0, g))
            walks[1, at] = walks[-1, at]  # two robots at one point at the same sample
            walks[-1, g // 2 :] = walks[-1, : g - g // 2][::-1]  # goes back the way it came
        for d in rng.uniform(0.05, 1.0, 2):
            chunk = int(rng.choice([1, 2, 3, 4, 5, 6, 7, 8, 9, 16, 32]))
            assert _same(meeting_records(walks, d, chunk), _plain_records(walks, d)), (case, d, chunk)


def test_first_true_of_each_row_equals_argmax():
    """meeting_records' first hit per row (packed bytes for chunks of 1, 2, 4, 8; argmax otherwise)
    against argmax, on rows with none, one and many True, including the last column."""
    from simplan.timing.meetings import _first_true

    rng = np.random.default_rng(2)
    for chunk in range(1, 20):
        hit = rng.random((500, chunk)) < rng.choice([0.02, 0.3, 0.9], (500, 1))
        hit[:5] = False
        hit[5, -1] = True
        found, idx = _first_true(chunk)(hit[:, :chunk])
        assert np.array_equal(found, np.flatnonzero(hit.any(1)))
        assert np.array_equal(idx, np.argmax(hit, 1)[found]) and idx.dtype.kind == "i"
        sliced = hit[::2]  # (a view that is not contiguous)
        found, idx = _first_true(chunk)(sliced)
        assert np.array_equal(idx, np.argmax(sliced, 1)[found])


def test_meeting_records_on_a_dense_plan_with_its_larger_chunks():
    """A dense plan (distance/step over DENSE_FROM: chunks of want/8 samples, not 16): the plain
    records, with two robots that pass each other slowly and one that never moves."""
    from simplan.timing import meetings

    t = np.linspace(0.0, 1.0, 1500)[:, None]
    walks = np.stack([np.c_[-3 + 6 * t, 0.3 * np.sin(7 * t)], np.c_[3 - 6 * t, 0.5 + 0 * t],
                      np.zeros((1500, 2)) + [0.0, 1.2]])  # fmt: skip
    step = np.linalg.norm(np.diff(walks, axis=1), axis=-1).max()
    for d in (0.6, 1.0):
        assert d / step > meetings.DENSE_FROM
        want = _plain_records(walks, d)
        assert len(want.fol) > 10  # (records: the first meetings, not every close pair)
        assert _same(meeting_records(walks, d), want)


@pytest.mark.parametrize("points", [8, 200, 5000])
def test_path_deviation_in_blocks_is_the_one_pass_float(monkeypatch, points):
    """path_deviation evaluates a block of plan segments at a time (a plan at the size bound took 4.9 GB
    in one pass, 3.5 GB with the blocks, fifteenth session): the largest of the blocks' largest is the
    very float of one pass, whatever the block size (down to one segment a block)."""
    from simplan.timing import team

    rng = np.random.default_rng(points)
    plans = [Plan(np.cumsum(rng.normal(0, 0.05, (n, t, 2)), axis=1), 0.1) for n, t in ((1, 2), (3, 7), (5, 90), (12, 61))]
    for plan in plans:
        spline = team_spline(plan)[2]
        monkeypatch.setattr(team, "_DEVIATION_POINTS", 1 << 40)
        whole = team.path_deviation(spline, plan.positions)
        monkeypatch.setattr(team, "_DEVIATION_POINTS", points)
        assert team.path_deviation(spline, plan.positions) == whole
