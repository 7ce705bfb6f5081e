"""Grid search: both searches equal a brute-force shortest path on small random grids."""

import math

import numpy as np
import pytest

from planners.data.astar import GridGraph, astar, path_cost
from planners.data.trajopt import arc_length, resample

MOVES = [(dr, dc, math.hypot(dr, dc)) for dr in (-1, 0, 1) for dc in (-1, 0, 1) if dr or dc]


def legal(free, a, b) -> bool:
    dr, dc = b[0] - a[0], b[1] - a[1]
    if max(abs(dr), abs(dc)) != 1 or not (free[tuple(a)] and free[tuple(b)]):
        return False
    return not (dr and dc) or bool(free[a[0] + dr, a[1]] and free[a[0], a[1] + dc])


def brute_force(free, start):
    """Bellman–Ford over all cells until nothing improves (slow, obviously right)."""
    h, w = free.shape
    dist = np.full((h, w), np.inf)
    dist[start] = 0.0
    changed = True
    while changed:
        changed = False
        for r in range(h):
            for c in range(w):
                if not free[r, c] or not np.isfinite(dist[r, c]):
                    continue
                for dr, dc, cost in MOVES:
                    rr, cc = r + dr, c + dc
                    if 0 <= rr < h and 0 <= cc < w and legal(free, (r, c), (rr, cc)):
                        if dist[r, c] + cost < dist[rr, cc] - 1e-12:
                            dist[rr, cc] = dist[r, c] + cost
                            changed = True
    return dist


def check_path(free, cells, start, goal):
    assert tuple(cells[0]) == start and tuple(cells[-1]) == goal
    assert all(legal(free, cells[k], cells[k + 1]) for k in range(len(cells) - 1))


@pytest.mark.parametrize("seed", range(6))
def test_searches_equal_brute_force(seed):
    rng = np.random.default_rng(seed)
    h, w = rng.integers(6, 14, 2)
    free = rng.random((h, w)) > rng.uniform(0.1, 0.4)
    cells = np.argwhere(free)
    start = tuple(int(v) for v in cells[rng.integers(len(cells))])
    truth = brute_force(free, start)
    graph = GridGraph(free)
    dist, pred = graph.search(start)
    np.testing.assert_allclose(dist, truth, rtol=0, atol=1e-9)  # every cell, inf where unreachable
    for goal in map(tuple, cells[rng.permutation(len(cells))[:8]]):
        goal = (int(goal[0]), int(goal[1]))
        p_star = astar(free, start, goal)
        p_dij = graph.path(dist, pred, goal)
        if np.isinf(truth[goal]):
            assert p_star is None and p_dij is None
            continue
        for p in (p_star, p_dij):
            check_path(free, p, start, goal)
            assert path_cost(p) == pytest.approx(truth[goal], abs=1e-9)


def test_free_space_path_is_octile_and_straight_line_cells():
    free = np.ones((30, 40), bool)
    p = astar(free, (2, 3), (20, 35))
    assert path_cost(p) == pytest.approx(32 - 18 + 18 * math.sqrt(2))
    assert len(p) == 33  # max(|dr|, |dc|) + 1 cells


def test_no_corner_cutting_between_diagonal_blocks():
    free = np.ones((2, 2), bool)
    free[0, 1] = free[1, 0] = False
    assert astar(free, (0, 0), (1, 1)) is None
    dist, pred = GridGraph(free).search((0, 0))
    assert np.isinf(dist[1, 1])


def test_resample_keeps_endpoints_and_arc_length():
    t = np.linspace(0, 1.5 * np.pi, 400)
    curve = np.stack([3 * np.cos(t), 2 * np.sin(t)], axis=1)
    r = resample(curve, 60)
    assert r.shape == (60, 2)
    assert np.array_equal(r[0], curve[0]) and np.array_equal(r[-1], curve[-1])
    assert arc_length(r) == pytest.approx(arc_length(curve), rel=0.01)
    steps = np.linalg.norm(np.diff(r, axis=0), axis=1)
    assert steps.max() / steps.min() < 1.02  # evenly spaced


def test_astar_planner_goes_around_obstacles():
    from planners.astar_planner import AStarPlanner
    from simplan.plan import min_obstacle_clearance
    from simplan.scenario import builtin

    sc = builtin("obstacle-swap-4")
    plan = AStarPlanner().plan(sc)
    assert plan.positions.shape == (4, 60, 2)
    assert np.allclose(plan.positions[:, 0], sc.starts) and np.allclose(plan.positions[:, -1], sc.goals)
    assert min_obstacle_clearance(plan.positions, sc.obstacle_field) >= sc.robot_radius
    assert plan.info["unreachable_robots"] == []


def test_smoothness_metric_is_turning_plus_length():
    from planners.data.trajopt import _smooth_basis

    rng = np.random.default_rng(0)
    n = 12
    x = rng.normal(size=(n, 2))
    line = x[0] + np.linspace(0, 1, n)[1:-1, None] * (x[-1] - x[0])
    y = np.linalg.solve(_smooth_basis(n - 2, 2.0, 3.0), x[1:-1] - line)
    acc = x[2:] - 2 * x[1:-1] + x[:-2]
    vel = np.diff(x, axis=0)
    vel_line = np.diff(np.concatenate([x[:1], line, x[-1:]]), axis=0)
    expected = 2.0 * (acc * acc).sum() + 3.0 / (n - 1) * ((vel * vel).sum() - (vel_line * vel_line).sum())
    assert (y * y).sum() == pytest.approx(expected, rel=1e-9)


def test_trajopt_straightens_free_space_paths_and_keeps_endpoints():
    from planners.data.trajopt import TrajoptConfig, optimize
    from planners.data.worlds import truncated_sdf_grid
    from simplan.geometry import ObstacleField

    grid = truncated_sdf_grid(ObstacleField([]), (0, 0), (10, 10), 0.05, cap=1.0)
    bent = np.array([[1.0, 1.0], [6.0, 1.0], [8.0, 3.0], [8.0, 8.0]])  # an octile-like staircase
    t = optimize(bent, grid, 0.3, TrajoptConfig(), 60)
    assert np.array_equal(t[0], bent[0]) and np.array_equal(t[-1], bent[-1])
    straight = np.linspace(bent[0], bent[-1], 60)
    assert np.abs(t - straight).max() < 1e-3
