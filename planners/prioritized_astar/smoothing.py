"""What the planner does with the searched paths: smooth the team's grid plan, or fall back for a robot
the search could not route.

The raw grid plan stops and turns instantly at v_max, which the timing layer (a_max, j_max) can only
follow by slowing the whole team ~4x. So the team's waypoints get a moving average over `smooth` steps
(same kernel for every robot, on the shared clock; starts and goals stay exact): executed durations
halve. The smoothed plan is kept only if it still keeps 2·radius + margin/2 between robots and
radius + inflate_margin/2 from obstacles (checked exactly between waypoints), else a shorter window,
else the raw plan. Diagonal moves (√2·v_max) are left for the timing layer to slow down.
"""

from __future__ import annotations

import math

import numpy as np

from simplan.plan import min_obstacle_clearance, min_pairwise_distance
from simplan.scenario import Scenario

from .reservation import Grid


def smoothed(raw: np.ndarray, scenario: Scenario, smooth: int, margin: float, inflate_margin: float):
    """The widest moving average (≤ `smooth` steps) that keeps the clearances; (plan, window)."""
    r, field = scenario.robot_radius, scenario.obstacle_field
    raw_d = min_pairwise_distance(raw)[0]
    raw_c = min_obstacle_clearance(raw, field)
    # never worse than the raw plan, where a failed robot already broke the margins
    need_d = min(2 * r + 0.5 * margin, raw_d)
    need_c = min(r + 0.5 * inflate_margin, raw_c)
    for w in range(smooth, 1, -1):
        # full convolution over start/goal padding: index 0 is the start, the last the goal, exactly
        pad = np.concatenate([np.repeat(raw[:, :1], w - 1, 1), raw, np.repeat(raw[:, -1:], w - 1, 1)], 1)
        win = np.lib.stride_tricks.sliding_window_view(pad, w, axis=1)  # (N, T + w - 1, 2, w)
        # mean as offset from the window's first point: a robot at rest stays exactly where it is
        cand = win[..., 0] + (win - win[..., :1]).mean(-1)
        if min_pairwise_distance(cand)[0] >= need_d and min_obstacle_clearance(cand, field) >= need_c:
            return cand, w
    return raw, 1


def fallback_path(scenario: Scenario, i: int, grid: Grid, cells, wait: int) -> np.ndarray:
    """Wait at the start until every higher-priority robot has arrived, then the independent path
    (a straight line when even that does not exist), one cell per step."""
    s, g = scenario.starts[i], scenario.goals[i]
    if cells is None:
        k = max(1, math.ceil(np.linalg.norm(g - s) / grid.res))
        route = np.linspace(s, g, k + 1)
    else:
        route = grid.sdf.cell_to_world(cells)
        route[0], route[-1] = s, g
        if len(route) == 1:
            route = np.stack([s, g])
    return np.concatenate([np.repeat(s[None], wait, 0), route])
