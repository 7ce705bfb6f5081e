"""Robots that follow each other both ways for long, timed as one in the per-robot search (robots.py).

Where two robots move close together for a long time (side by side through a door, or passing each
other slowly, as ORCA's plans do), each is the other's leader at one grid time and its follower at
the next: hundreds of constraints each way (a "ladder"). The per-robot search then creeps: every
rebuild of one moves the other's releases on by a grid step, a repair each, and it spends its budget.
Such robots are joined (connected components of the pairs of the same speed limit with at least LADDER_S
seconds of plan time of constraints each way, or a sixth of a shorter plan's time; where that search gives
up, robots.time_robots joins them across limits too) and timed as ONE path: the members'
smoothed plan paths as one path in the plane^m, resampled by its arc length and re-fitted (paths.py's
fit, in 2m columns), with one phase.
The group is then always in a configuration of the plan (its own clearance), so the constraints among
its members hold by construction and are dropped. A constraint with a robot outside carries over, a
member's arc length turned into the group's arc length where the member first is that far along (a
follower must not even be there before its release; a leader has passed its point from then on).
Nothing here is trusted either: the reference is proven like every other (proof.py).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.interpolate import BSpline, make_interp_spline
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components

from simplan.timing.meetings import Constraints
from simplan.timing.paths import (
    SAMPLES,
    PathFits,
    RobotPath,
    knot_count,
    merge_stretches,
    rest_free_ends,
    stretch_count,
)
from simplan.timing.phase import derivatives, phase_limits_many, stretch_max_norm2d
from simplan.timing.pieces import power_series

LADDER_S = 1.0  # s of plan time with constraints both ways that join two robots
# ... or this share of the plan's duration where that is less: plan time is the planner's own clock, and a
# closed loop's replans run a 6 m remainder in 1.5 s of it (a ladder there spans 0.5 s). A plan of 6 s or
# more (every first plan the benchmarks cache) is joined as before.
LADDER_SHARE = 1 / 6
GROUP_MAX = 8  # larger components stay single robots
# No groups in teams of more robots (where robots.PROFILES_MAX caps the search's budget): on the 24 crowd
# plans of 36-100 robots measured, no search settled with groups or without, and the groups' attempt cost
# up to 0.3 s more (e-blocks-100, unpolished diffusion: 0.94 → 1.13 s).
TEAM_MAX = 32
# A member's |q'| varies along the group's path (a robot's own has |q'| ≈ 1), so the largest of 10 samples
# a stretch can miss its peak: by up to 1.4e-5 of it (measured, 3 of 45 grouped results, which then
# overshot the limits and were timed again 2 % slower); the bounds are raised by this share.
_MARGIN = 1e-4
_BEHIND_M = 1e-9  # a member's arc length counts as reached this close below it


def ladder_groups(
    cons: Constraints, n: int, grid_step: float, moving=None, plan_s: float = math.inf, v_max=None
) -> list[np.ndarray]:
    """The groups (ascending robot indices, ≥ 2 robots each) of robots joined by ladders: pairs with
    at least min(LADDER_S, LADDER_SHARE × plan_s) s (records × grid step) of constraints each way, both
    robots moving (moving: (n,) bools, None: all), of the same speed limit (v_max: (n,), None: all the
    same). A robot that stays put meets a passing one both ways at once, but its constraints as a
    follower bind nothing (it never reaches a threshold), and in a group they would hold the group at its
    start. A group runs at its slowest member's limits, so a weakened robot in one would drag the others
    to its pace, and through them every robot they are laddered with (docs/closed_loop_maps.md, twentieth
    session: a queue through a bottleneck, the whole team at 0.3 m/s)."""
    if not math.isfinite(LADDER_S) or len(cons.fol) == 0 or n < 2:
        return []
    counts = np.bincount(np.asarray(cons.fol) * n + np.asarray(cons.lead), minlength=n * n).reshape(n, n)
    ladder = np.minimum(counts, counts.T) * grid_step >= min(LADDER_S, LADDER_SHARE * plan_s)
    if moving is not None:
        ladder &= np.outer(moving, moving)
    if v_max is not None:
        ladder &= np.equal.outer(v_max, v_max)
    if not ladder.any():
        return []
    _, label = connected_components(csr_matrix(ladder), directed=False)
    sizes = np.bincount(label)
    return [np.flatnonzero(label == c) for c in np.flatnonzero((sizes > 1) & (sizes <= GROUP_MAX))]


class Joint:
    """The search's entities (single robots' own paths, then one path per group), the constraints
    between entities, and each robot's path for sampling the result."""

    def __init__(self, fits: PathFits, paths: list[RobotPath], cons: Constraints, groups, v_max, a_max: float,
                 j_max: float, initial_velocity=None):  # fmt: skip
        n = len(paths)
        self.entity_of = np.arange(n)
        in_group = np.zeros(n, bool)
        for g in groups:
            in_group[g] = True
        singles = np.flatnonzero(~in_group)
        self.singles = singles
        self.entity_of[singles] = np.arange(len(singles))
        self.entities = [paths[i] for i in singles]
        self._fits, self._groups, self._member_paths = fits, [], None  # groups: (members, path, combined)
        self.along = {}  # member: (its dense arc lengths, its group's at the same samples)
        for e, members in enumerate(groups, len(singles)):
            self.entity_of[members] = e
            v0 = None if initial_velocity is None else initial_velocity[members]
            path, combined = group_paths(fits, members, float(np.min(v_max[members])), a_max, j_max, v0)
            self.entities.append(path)
            self._groups.append((members, path, combined))
            for m in members:
                self.along[int(m)] = (fits.cum[m], combined)
        self.constraints = self._carried(cons)
        self.settled = False  # set by time_robots where the entities' profiles are its result

    def sample_paths(self, paths: list[RobotPath]) -> list[RobotPath]:
        """Each robot's path for sampling the result: a member's own columns of its group's path (made
        when first asked for: only where the groups' search settled), the others' from `paths`."""
        if self._member_paths is None:
            self._member_paths = {}
            for members, path, combined in self._groups:
                own = member_paths(self._fits, members, path, combined)
                self._member_paths.update(zip((int(m) for m in members), own))
        return [self._member_paths.get(i, p) for i, p in enumerate(paths)]

    def _carried(self, cons: Constraints) -> Constraints:
        fol, thr, lead, lead_s = (np.asarray(x) for x in cons)
        ef, el = self.entity_of[fol], self.entity_of[lead]
        keep = ef != el
        fol, thr, lead, lead_s, ef, el = fol[keep], thr[keep], lead[keep], lead_s[keep], ef[keep], el[keep]
        thr, lead_s = thr.astype(float), lead_s.astype(float)
        for r, (own, combined) in self.along.items():
            for sel, values in ((fol == r, thr), (lead == r, lead_s)):
                k = np.searchsorted(own, values[sel] - _BEHIND_M, side="left")
                values[sel] = combined[np.minimum(k, len(combined) - 1)]
        return Constraints(ef, thr, el, lead_s)

    def entity_profiles(self, robot_profiles: list, free_profile) -> list:
        """The entities' first profiles: the single robots' from robot_profiles, each group's
        free_profile(its path)."""
        groups = self.entities[len(self.singles) :]
        return [robot_profiles[i] for i in self.singles] + [free_profile(p) for p in groups]

    def robot_profiles(self, profiles: list) -> list:
        """Each robot's profile: its entity's."""
        return [profiles[e] for e in self.entity_of]


class Regroup:
    """robots.time_robots' `regroup`: the Joint of the ladder groups (None where there are none, or in
    teams over TEAM_MAX), kept to sample the result. Robots in motion (a closed loop's replan) start their
    group's phase at the rate that best explains their velocities along it, as a single robot's phase and
    the team's do."""

    def __init__(self, fits: PathFits, grid, v_max, a_max: float, j_max: float, initial_velocity=None):
        self.fits, self.grid_step = fits, float(grid[1] - grid[0]) if len(grid) > 1 else 1.0
        self.plan_s = float(grid[-1] - grid[0]) if len(grid) > 1 else math.inf
        self.limits = (v_max, a_max, j_max)
        self.v0 = initial_velocity if initial_velocity is not None and np.any(initial_velocity) else None
        self.joint = None

    def __call__(self, paths: list[RobotPath], cons: Constraints, groups=None):
        """The Joint of `groups` (None: the ladder groups of robots of the same speed limit); None where
        there are none."""
        self.joint = None
        if len(paths) > TEAM_MAX:
            return None
        groups = self._groups(paths, cons, across=False) if groups is None else groups
        self.joint = Joint(self.fits, paths, cons, groups, *self.limits, self.v0) if groups else None
        return self.joint

    def groupings(self, paths: list[RobotPath], cons: Constraints, ladders: str = "same") -> list:
        """The ladder groupings time_robots searches, in turn, each a list of groups: "same", those of
        robots of the same speed limit, then, where ladders across limits join robots those leave apart,
        those across limits (a weakened robot's group runs at its pace, but that search can settle where
        the robots on their own creep: docs/closed_loop_maps.md, twentieth session); "across": that
        second one alone, [] where it is the first."""
        if len(paths) > TEAM_MAX:
            return [] if ladders == "across" else [[]]
        same = self._groups(paths, cons, across=False)
        joined = self._groups(paths, cons, across=True) if np.ptp(self._v_max(len(paths))) > 0 else same
        differ = [g.tolist() for g in joined] != [g.tolist() for g in same]
        if ladders == "across":
            return [joined] if differ else []
        return [same, joined] if differ else [same]

    def _v_max(self, n: int) -> np.ndarray:
        return np.broadcast_to(np.asarray(self.limits[0], float), n)

    def _groups(self, paths, cons, across: bool) -> list[np.ndarray]:
        moving = np.array([p.q is not None for p in paths], bool)
        v_max = None if across else self._v_max(len(paths))
        return ladder_groups(cons, len(paths), self.grid_step, moving, self.plan_s, v_max)

    def sample_paths(self, paths: list[RobotPath]) -> list[RobotPath]:
        """The paths the search's profiles run along: the groups' where their search settled."""
        return self.joint.sample_paths(paths) if self.joint is not None and self.joint.settled else paths


def group_paths(fits: PathFits, members, v_max: float, a_max: float, j_max: float, v0=None):
    """(the group's path for the search, the group's arc length at each dense sample). The phase limits
    per stretch are the smallest of the members' (phase_limits_many of each member's largest |q'|, |q''|, |q'''| there: a phase within each member's limits is within
    the smallest), merged as paths.py merges a robot's. v0: the members' velocities (g, 2), or None (at
    rest): the phase starts at their least-squares rate along q'(0), within the first stretch's rate (as
    paths.PathFits.paths starts one robot's)."""
    x, y = fits.x[members], fits.y[members]
    steps = np.sqrt((np.diff(x, axis=1) ** 2 + np.diff(y, axis=1) ** 2).sum(axis=0))
    combined = np.r_[0.0, np.cumsum(steps)]
    length = float(combined[-1])
    keep, at, s_knots = _resampling(combined)
    g = len(members)
    cols = []
    for r in range(g):
        cols += [np.interp(s_knots, at, x[r, keep]), np.interp(s_knots, at, y[r, keep])]
    q = make_interp_spline(s_knots, np.stack(cols, axis=1), k=5, bc_type=rest_free_ends(2 * g))
    fine = np.linspace(0.0, length, SAMPLES * stretch_count(length) + 1)
    bounds = [stretch_max_norm2d(d(fine).reshape(len(fine), g, 2), SAMPLES) * (1 + _MARGIN) for d in derivatives(q)]
    # (the cap: no member faster than v_max, so the group's arc length grows at most √g·v_max; it keeps
    # a member that hardly moves in a stretch from allowing a rate its acceleration bound cannot follow)
    cap = v_max * math.sqrt(g)
    lims = np.min([phase_limits_many(bounds[0][:, r], bounds[1][:, r], bounds[2][:, r], v_max, a_max, j_max, cap)
                   for r in range(g)], axis=0)  # fmt: skip
    edges, stretch_lims = merge_stretches({0: (length, lims)})[0]
    rate0 = 0.0
    if v0 is not None:
        d1 = q.derivative()(0.0)
        rate0 = float(np.clip(np.dot(d1, np.ravel(v0)) / max(np.dot(d1, d1), 1e-12), 0.0, stretch_lims[0][0]))
    path = RobotPath(q, length, np.zeros(2), edges, stretch_lims, combined[fits.grid_idx], rate0)
    return path, combined


def _resampling(combined: np.ndarray) -> tuple:
    """(the dense samples that advance, the group's arc length there, the resampled knots) from the
    group's arc length at each dense sample (paths.py's resampling, in 2g columns)."""
    keep = np.r_[True, np.diff(combined) > 1e-12]
    length = float(combined[-1])
    return keep, combined[keep], np.linspace(0.0, length, knot_count(length))


def member_paths(fits: PathFits, members, path: RobotPath, combined: np.ndarray) -> list[RobotPath]:
    """Each member's path for sampling: its own two columns of the group's path `path` (group_paths',
    with the group's arc length at each dense sample), with the group's edges, limits and arc lengths,
    and its largest distance from its dense samples."""
    q, length = path.q, path.length
    keep, at, s_knots = _resampling(combined)
    h = length / (len(s_knots) - 1)
    own = []
    for r, m in enumerate(members):
        qm = BSpline.construct_fast(q.t, np.ascontiguousarray(q.c[:, 2 * r : 2 * r + 2]), 5)
        off = qm(at) - np.stack([fits.x[m, keep], fits.y[m, keep]], axis=1)
        error = float(np.sqrt((off**2).sum(axis=1)).max())
        own.append(RobotPath(qm, length, qm(length), path.edges, path.lims, path.s_grid, 0.0, error, None,
                             power_series(qm, s_knots, h), h))  # fmt: skip
    return own
