"""Group timing (`--timing groups`): one team phase per group of robots that ever come near each other.

Two robots whose smoothed plan paths never come within `distance` of each other — at ANY two times, not
just the same time — cannot meet whatever their clocks, so they need no common clock at all. Robots are
grouped by that relation (connected components, via a k-d tree on the paths sampled on the plan-time
grid); each group gets the team timing (team.py) on its own, at the slowest member's speed limit, so a
weakened robot slows only its own group. A swap where everyone crosses the centre is one group (= team
timing); separated robots on a random field or a robot far from a slowed one go at their own pace.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from simplan.plan import Plan
from simplan.timing.meetings import close_pairs
from simplan.timing.reference import Reference, held_at_rest
from simplan.timing.team import time_team


def interaction_groups(grid_positions: np.ndarray, distance: float, pairs=None) -> list[list[int]]:
    """Robots (N, G, 2 path samples) joined when any two of their samples are closer than distance;
    pairs: the samples' meetings.close_pairs if known."""
    n = grid_positions.shape[0]
    if n < 2:
        return [list(range(n))]
    ri, _, rj, _ = close_pairs(grid_positions, distance) if pairs is None else pairs
    graph = coo_matrix((np.ones(len(ri)), (ri, rj)), shape=(n, n))
    k, label = connected_components(graph, directed=False)
    return [np.flatnonzero(label == c).tolist() for c in range(k)]


def team_timer(limits, v_max, control_dt, v0, waypoint_tolerance, segments):
    """time_groups' `time_one` of the group timing: a group on its own team phase (team.py), at the
    slowest member's speed limit."""

    def time_one(sub: Plan, rows) -> Reference:
        lim = replace(limits, v_max=float(np.min(v_max[rows])))
        return time_team(sub, lim, control_dt, None if v0 is None else v0[rows], waypoint_tolerance, segments)

    return time_one


def time_groups(plan: Plan, groups, control_dt: float, time_one) -> Reference:
    """Each group timed on its own, `time_one(its sub-plan, its rows)` → a Reference from t = 0 at
    control_dt (team_timer's for the group timing; the default chain for robots of different limits, see
    time_plan); one Reference of all robots that holds the groups that finish first at their goals, at rest."""
    parts = [(rows, time_one(Plan(positions=plan.positions[rows], dt=plan.dt), rows)) for rows in groups]
    steps = max(len(ref.t) for _, ref in parts)
    n = plan.n_robots
    pos, vel, acc = np.zeros((n, steps, 2)), np.zeros((n, steps, 2)), np.zeros((n, steps, 2))
    for rows, ref in parts:
        pos[rows], vel[rows], acc[rows] = held_at_rest(ref.positions, ref.velocities, ref.accelerations, steps)
    t = np.arange(steps) * control_dt
    deviation = max(ref.max_path_deviation_m for _, ref in parts)
    return Reference.sampled(t, pos, vel, acc, control_dt, "groups", deviation, max(ref.stretch for _, ref in parts))
