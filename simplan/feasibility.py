"""Clearance margins (named once) and the exact swept check every plan passes before it is handed on.

Geometry comes from the scenario: two robots of radius r touch at centre distance 2r, a robot touches an
obstacle at centre clearance r. Every consumer adds a margin from `MARGINS` to those:

  check            the plan check below: centres ≥ 2r + check apart, ≥ r + check from obstacles, along
                   the whole piecewise-linear plan (the PD controller tracks the timed plan within a few cm)
  cost_robot       where the diffusion cost's collision hinge rests: 2r + cost_robot (1.1 m at r = 0.3)
  cost_obstacle    where its obstacle hinge rests: r + cost_obstacle (1.0 m at r = 0.3)
  baseline_robot   prioritized-astar's reservation separation beyond 2r
  baseline_obstacle  astar / prioritized-astar grid inflation beyond r
  orca             added to ORCA's agent radius

The check is exact between waypoints: both robots of a pair move linearly over a segment, so their
closest approach is closed form (simplan.plan.segment_distances); the signed distance of one convex
obstacle is a convex function along a segment, so its minimum is found by golden-section search to 1e-9
of the segment (segments that cannot come close, by the SDF's 1-Lipschitz bound, are skipped). A reading
is a violation when it falls short by more than TOLERANCE_M (1 mm).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from simplan import obstacle_tiles
from simplan.errors import UserError
from simplan.geometry import closest_pair
from simplan.plan import closest_approach


@dataclass(frozen=True)
class Margins:
    check: float = 0.05
    cost_robot: float = 0.5
    cost_obstacle: float = 0.7
    baseline_robot: float = 0.1
    baseline_obstacle: float = 0.1
    orca: float = 0.065  # 0.05 let ORCA's dense crowds (e-blocks-64/-100) cut into the check by 1-5 mm

    def to_dict(self) -> dict:
        return asdict(self)


MARGINS = Margins()
# depth below which a reading is a tie, not a violation: ORCA slides along obstacles at exactly its
# inflated radius, and float rounding then reads ~1e-6 m of depth
TOLERANCE_M = 1e-3


def separation(radius: float, margin: float) -> float:
    """Required centre distance between two robots of `radius`."""
    return 2.0 * float(radius) + float(margin)


def clearance(radius: float, margin: float) -> float:
    """Required centre-to-surface distance of a robot of `radius`."""
    return float(radius) + float(margin)


def check_starts(scenario, margins: Margins = MARGINS) -> None:
    """Starts that already break the check's separation or clearance: one-line UserError naming robots
    (no plan can be feasible from them; a goal that does is a scene without solution, reported by the
    plan check instead). Short by at most TOLERANCE_M is no violation, as in the plan check (a robot at
    a cell centre of a grid map's smallest cell is cell/2 from the wall up to float rounding)."""
    s = scenario.starts
    sep, clr = (
        separation(scenario.robot_radius, margins.check),
        clearance(scenario.robot_radius, margins.check),
    )
    if len(s) > 1:
        i, j, d = closest_pair(s)
        if d < sep - TOLERANCE_M:
            raise UserError(
                f"robots {i} and {j} start {d:.3f} m apart, closer than 2·radius + margin "
                f"= {sep:.3f} m (robot_radius {scenario.robot_radius}, check margin {margins.check})"
            )
    if len(scenario.obstacles):
        c = scenario.obstacle_field.sdf(s)
        i = int(np.argmin(c))
        if c[i] < clr - TOLERANCE_M:
            raise UserError(
                f"robot {i} starts {c[i]:.3f} m from an obstacle, closer than radius + margin = {clr:.3f} m"
            )


def segment_obstacle_clearance(a: np.ndarray, b: np.ndarray, field, within: float | None = None):
    """Smallest signed distance to each obstacle along segments a → b (S, 2): (S, M) values and the
    (S, M) segment fractions where they fall (golden section: the SDF of a convex set is convex).
    within: only values below it are wanted; a pair whose bounding boxes are farther apart than that
    is not searched (value +inf, fraction 0): on a grid map of a thousand boxes most pairs are. Each
    pair searched is the same floats either way (the search runs pair by pair, elementwise)."""
    out, frac = np.full((len(a), len(field)), np.inf), np.zeros((len(a), len(field)))
    lo, hi = field.bounding_boxes()
    reach = math.inf if within is None else float(within) + obstacle_tiles.MARGIN_M
    s_lo, s_hi = np.minimum(a, b) - reach, np.maximum(a, b) + reach
    for k in range(0, len(a), _SEGMENTS_PER_CHUNK):  # (S × M pairs a chunk at a time)
        sl = slice(k, k + _SEGMENTS_PER_CHUNK)
        near = ((lo[None] <= s_hi[sl, None]) & (hi[None] >= s_lo[sl, None])).all(axis=-1)
        seg, obs = np.nonzero(near)
        seg += k
        if len(seg):
            out[seg, obs], frac[seg, obs] = _pairs_clearance(a[seg], b[seg] - a[seg], obs, field)
    return out, frac


_SEGMENTS_PER_CHUNK = 4096


def _pairs_clearance(a: np.ndarray, e: np.ndarray, obs: np.ndarray, field):
    """(value, fraction) of segment k (a[k] + t·e[k]) against obstacle obs[k]: segment_obstacle_clearance's
    golden section and ends, pair by pair."""

    def f(t):
        return field.distances_to(a + t[:, None] * e, obs)

    lo, hi = np.zeros(len(a)), np.ones(len(a))
    g = (math.sqrt(5.0) - 1.0) / 2.0
    for _ in range(44):  # the bracket shrinks by 0.618 per step: 0.618^44 < 1e-9
        x1, x2 = hi - g * (hi - lo), lo + g * (hi - lo)
        left = f(x1) <= f(x2)  # convex: the minimum lies in [lo, x2], else in [x1, hi]
        hi, lo = np.where(left, x2, hi), np.where(left, lo, x1)
    t = 0.5 * (lo + hi)
    ends = np.stack([field.distances_to(a, obs), field.distances_to(a + e, obs), f(t)])
    pick = ends.argmin(0)
    return np.take_along_axis(ends, pick[None], 0)[0], np.choose(pick, [np.zeros_like(t), np.ones_like(t), t])


def check_plan(positions, scenario, dt: float, margins: Margins = MARGINS, max_listed: int = 20) -> dict:
    """Exact swept check of a plan (N, T, 2) against the scenario's radius and obstacles.

    A pair (or robot–obstacle) already closer than required at the plan's first waypoint is held to its
    initial distance instead (a replan from a pushed state must not be rejected for where it starts).
    Returns the report's `check` facts: feasible, required distances, worst depths and the violations
    (kind, robots, time, depth), deepest first, at most `max_listed` of them, each pair or robot once.
    """
    p = np.asarray(positions, float)
    n, t = p.shape[:2]
    r = scenario.robot_radius
    sep, clr = separation(r, margins.check), clearance(r, margins.check)
    violations = []
    worst_pair = worst_obs = 0.0
    if n > 1 and t > 1:
        for i in range(n - 1):  # one robot against all later ones: memory O(N·T), not O(N²·T)
            d = p[i] - p[i + 1 :]  # (n-i-1, T, 2)
            closest, s = closest_approach(d[:, :-1], d[:, 1:])
            need = np.minimum(sep, np.linalg.norm(d[:, 0], axis=-1) - 1e-9)
            depth = need[:, None] - closest
            k = depth.argmax(1)
            best = depth[np.arange(len(k)), k]
            for jj in np.flatnonzero(best > TOLERANCE_M):
                violations.append(
                    {
                        "kind": "robots",
                        "robots": [i, i + 1 + int(jj)],
                        "time_s": float((k[jj] + s[jj, k[jj]]) * dt),
                        "depth_m": float(best[jj]),
                    }
                )
            worst_pair = max(worst_pair, float(best.max(initial=0.0)))
    field = scenario.obstacle_field
    if len(field) and t > 1:
        a, b = p[:, :-1].reshape(-1, 2), p[:, 1:].reshape(-1, 2)
        # (only SDF values below clr + margin, or below clr + the longest half segment, decide anything:
        # the SDF is asked for those only, the very floats there)
        need_all = np.minimum(clr, field.sdf(p[:, 0], below=clr + obstacle_tiles.MARGIN_M) - 1e-9)  # (N,)
        need = np.repeat(need_all, t - 1)
        half = 0.5 * np.linalg.norm(b - a, axis=-1)
        reach = clr + float(half.max(initial=0.0)) + obstacle_tiles.MARGIN_M
        near = np.minimum(field.sdf(a, below=reach), field.sdf(b, below=reach)) - half < need  # 1-Lipschitz
        idx = np.flatnonzero(near)
        if len(idx):
            # (only depths > 0 count, so only values below the clearance: need ≤ clr)
            vals, frac = segment_obstacle_clearance(a[idx], b[idx], field, within=clr)
            depth = need[idx, None] - vals  # (S, M)
            seg_depth = depth.max(1)
            for robot in np.unique(idx[seg_depth > TOLERANCE_M] // (t - 1)):
                rows = np.flatnonzero((idx // (t - 1) == robot) & (seg_depth > TOLERANCE_M))
                row = rows[np.argmax(seg_depth[rows])]
                obstacle = int(depth[row].argmax())
                step = int(idx[row] % (t - 1))
                violations.append(
                    {
                        "kind": "obstacle",
                        "robots": [int(robot)],
                        "obstacle": obstacle,
                        "time_s": float((step + frac[row, obstacle]) * dt),
                        "depth_m": float(seg_depth[row]),
                    }
                )
            worst_obs = max(worst_obs, float(seg_depth.max(initial=0.0)))
    violations.sort(key=lambda v: -v["depth_m"])
    return {
        "feasible": not violations,
        "required_robot_distance_m": sep,
        "required_obstacle_clearance_m": clr,
        "margins": margins.to_dict(),
        "tolerance_m": TOLERANCE_M,
        "violation_count": len(violations),
        "worst_robot_depth_m": worst_pair,
        "worst_obstacle_depth_m": worst_obs,
        "violations": violations[:max_listed],
    }


def describe(check: dict) -> str:
    """One line for the user about an infeasible plan."""
    v = check["violations"][0]
    who = (
        f"robots {v['robots'][0]} and {v['robots'][1]}"
        if v["kind"] == "robots"
        else f"robot {v['robots'][0]}"
    )
    what = (
        "closer than 2·radius + margin"
        if v["kind"] == "robots"
        else f"inside obstacle {v['obstacle']}'s margin"
    )
    return (
        f"plan is INFEASIBLE ({check['violation_count']} violation(s)): {who} {what} by {v['depth_m']:.3f} m "
        f"at t = {v['time_s']:.2f} s"
    )
