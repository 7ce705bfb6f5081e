"""Time-parameterise a Plan with ruckig into a proven Reference.

`time_plan(plan, limits)` (timing="team", this function's default): one phase for the whole team
(team.py; from rest the fastest of its stretch counts and acceleration shares). `timing="release"`: that team clock while a robot still interacts, its own pace after its
last interaction (release.py). `timing="robots"` (the command line's default): each robot at its own
time-optimal pace along its own path, coupled only where the plan has robots interact (robots.py); it
must beat the best proven clock, which is the automatic fallback whenever the per-robot result fails
its proof or is slower (measured in docs/makespan.md: on the dense swaps it is). Where the robots' limits
differ (a weakened robot in a closed loop) it also tries each zone's order of passage re-chosen (reorder.py)
and, where its result fails the proof, its lead points cleared further (meetings.cleared_leads). `timing="planned"`: the
plan on its own clock, rest to rest (planned.py), where that meets the limits and the proof. The best
clock (also `release`'s result) is the shortest proven one of {planned, release, team}.
`timing="online"`: every robot at its own pace in the plan's order of passage, simulated forward in
time (online.py: it cannot deadlock); opt-in only: on the crowd maps it beat the team clock on 2 of 6
plans tried, at 6-12 s CPU a try (docs/makespan.md, *Eighth session, crowds*).
Every Reference returned carries the proof (proof.py: 2D-norm limits on the samples, swept pairwise
distance ≥ the plan's minimum − 5 cm), the makespan, per-robot finish times and the lower bound in `info`.
"""

from __future__ import annotations

import functools
from dataclasses import replace

import numpy as np

from simplan.errors import UserError
from simplan.plan import Plan
from simplan.scenario import Limits
from simplan.timing.groups import interaction_groups, team_timer, time_groups
from simplan.timing.joint import Regroup
from simplan.timing.meetings import close_pairs, meeting_records, precedence_arrays
from simplan.timing.online import time_online
from simplan.timing.paths import PathFits
from simplan.timing.phase import norm2d
from simplan.timing.planned import time_planned
from simplan.timing.proof import (
    DISTANCE_TOLERANCE_M,
    INTERACTION_M,
    limit_ratios,
    lower_bound_s,
    prove,
    swept_min_distance,
)
from simplan.timing.reference import Reference
from simplan.timing.release import never_released_last, release_points, time_release
from simplan.timing.reorder import reordered
from simplan.timing.robots import HETEROGENEOUS_BUDGET, Unresolved, alone_too_slow, free_profile, time_robots
from simplan.timing.sampling import sample_robots
from simplan.timing.team import path_deviation, team_phase, team_spline, time_team

TIMINGS = ("team", "groups", "release", "robots", "planned", "online")
CONFLICT_PAD_M = 0.05
# A precedence record's leader point is moved on until the pair is this much clearer than the proof needs
# there (meetings.cleared_leads): it releases the follower at grid samples, and between samples the pair
# comes a little closer. Measured on five replans of two maps (docs/closed_loop_maps.md, eighteenth
# session): 2 cm left one 1 mm short of the proof; 3.5 cm proved four of five; 5 cm three.
RECORD_MARGIN_M = 0.035
HETEROGENEOUS_SLACK = 1.25
# Where the robots' limits differ and the per-robot result fails its proof, it is searched again with each
# record's lead point also cleared of the follower's path this many grid steps on from its threshold
# (meetings.cleared_leads): a weakened leader crept past by its follower failed the proof by 0.04 mm to 2 cm
# on three of six replans of b-door-1.2-4, and the team clock then ran all four robots at 0.3 m/s; cleared
# so from the start, two of the other three gave up (docs/closed_loop_maps.md, nineteenth session).
FOLLOW_STEPS = 1
# The reordered searches' budget scale (robots' limits differ; reorder.py). Measured on 12 replans of two
# maps (docs/closed_loop_maps.md, nineteenth session): at HETEROGENEOUS_BUDGET the timing cost up to 4.3 ×
# the CPU of the plan's order alone, for the same results.
REORDER_BUDGET = 1
# by_groups looks for interaction groups on teams of at most this many robots (it lists every close pair)
GROUPS_MAX = 32


def time_plan(
    plan: Plan,
    limits: Limits,
    control_dt: float = 0.01,
    initial_velocity: np.ndarray | None = None,
    waypoint_tolerance: float = 0.015,
    segments: int | None = None,
    timing: str = "team",
    robot_v_max: np.ndarray | None = None,
) -> Reference:
    """A Reference at `control_dt` from rest (or from `initial_velocity`, (N, 2)) to rest, within
    `limits` (2D norms); robot_v_max (N,) gives robots their own speed limits (a weakened robot).
    The team timing uses the slowest robot's limit for everyone. segments: team.team_phase's (None:
    the fastest of its stretch counts and acceleration shares; an int: that count, share ½)."""
    if timing not in TIMINGS:
        raise UserError(f"unknown timing '{timing}' (choices: {', '.join(TIMINGS)})")
    _check_options(control_dt, waypoint_tolerance, segments)
    n = plan.n_robots
    v_max = np.full(n, limits.v_max) if robot_v_max is None else np.asarray(robot_v_max, float).reshape(n)
    # Robots of different limits (a weakened one): the team clock runs everyone at the slowest one's, so the
    # per-robot and online results are kept up to HETEROGENEOUS_SLACK × its makespan (measured: a robot
    # slowed to 0.3 m/s needed 9.97 s alone on its re-fitted path against the team's 9.78 s, and the
    # fallback then dragged the far robots to 0.3 m/s), the search gets HETEROGENEOUS_BUDGET × its budget,
    # and each interaction group is timed on its own (by_groups), the team's search only where there is one.
    mixed = bool(np.ptp(v_max) > 0)
    slack = HETEROGENEOUS_SLACK if mixed else 1.0
    plan_min = swept_min_distance(plan.positions)  # the value of plan.min_pairwise_distance, by branch and bound
    bound = lower_bound_s(plan.positions[:, 0], plan.positions[:, -1], v_max, limits.a_max, limits.j_max)
    v0 = None if initial_velocity is None else np.asarray(initial_velocity, float).reshape(n, 2)
    team_limits = replace(limits, v_max=float(v_max.min()))

    def proof_of(ref):  # (every result but the team clock's is proven at each robot's own limits)
        return prove(ref, plan.positions, v_max, limits.a_max, limits.j_max, plan_min)

    fitted = team_spline(plan, waypoint_tolerance)  # fitted once: every timing below starts from it

    @functools.cache
    def deviation():  # of the fitted spline from the plan: the same for every timing that drives it
        return path_deviation(fitted[2], plan.positions)

    @functools.cache
    def team():  # computed at most once, only when needed
        return team_phase(plan, team_limits, control_dt, v0, waypoint_tolerance, segments, fitted, deviation)

    @functools.cache
    def team_proof():
        return prove(team().ref, plan.positions, team_limits.v_max, limits.a_max, limits.j_max, plan_min)

    def team_result(why=None):
        return _with_info(team().ref, team_proof(), bound, timing, why)

    if timing == "team":
        return team_result()
    spline = fitted[2]
    grid, grid_positions, distance = interaction_grid(fitted, plan_min)

    @functools.cache
    def pairs():  # plan samples closer than the interaction distance (the groups and online timings)
        return close_pairs(grid_positions, distance)

    @functools.cache
    def records():  # what release and precedence read off those pairs, found without listing them
        return meeting_records(grid_positions, distance)

    @functools.cache
    def released():  # the team clock, each robot at its own pace after its last interaction; None if
        # no faster or unproven
        if never_released_last(team(), grid_positions, grid, distance):  # (then no release points needed)
            return None
        try:
            points = release_points(grid_positions, grid, distance, records())
            ref = time_release(team(), points, v_max, limits.a_max, limits.j_max, control_dt)
        except RuntimeError:
            return None
        if ref is None or ref.finish_times().max() >= team().ref.finish_times().max():
            return None
        proof = proof_of(ref)
        return (ref, proof) if proof["ok"] else None

    @functools.cache
    def planned():  # the plan on its own clock, rest to rest (planned.py); None if unproven or in motion
        if v0 is not None and np.any(v0):
            return None
        ref = time_planned(plan, fitted, v_max, limits.a_max, limits.j_max, control_dt, waypoint_tolerance)
        proof = None if ref is None else proof_of(ref)
        return (ref, proof) if proof and proof["ok"] else None

    def makespan(ref):
        return float(ref.finish_times().max())

    @functools.cache
    def clock():  # the shortest proven single clock of {planned, release, team} (team also unproven)
        best = released() or (team().ref, None)
        if planned() and (
            makespan(planned()[0]) < makespan(best[0]) or (best[1] is None and not team_proof()["ok"])
        ):
            return planned()
        return best

    def best_clock(why=None):
        ref, proof = clock()
        return team_result(why) if proof is None else _with_info(ref, proof, bound, timing, why)

    # (where the per-robot search releases a follower: the proof's clearance + RECORD_MARGIN_M)
    clear_m = (min(plan_min, INTERACTION_M) if np.isfinite(plan_min) else 0.0) - DISTANCE_TOLERANCE_M
    clear_m += RECORD_MARGIN_M

    def robots(beat, pairs_of=None, budget_scale=None, follow_steps=0, ladders="same"):
        """The per-robot search's reference (Unresolved where it gives up). pairs_of(paths): the close pairs
        its precedence is made of (None: the plan's records, in the plan's order); ladders: robots.time_robots'."""

        def precedence(paths):
            pairs = records() if pairs_of is None else pairs_of(paths)
            return precedence_arrays(paths, grid_positions, distance, pairs, clear_m, follow_steps)

        scale = budget_scale or (HETEROGENEOUS_BUDGET if mixed else 1)
        return _time_robots(plan, spline, grid, limits, v_max, control_dt, v0, beat, deviation(), precedence, scale,
                            ladders)  # fmt: skip

    def attempt(beat, *args, **options):  # robots(beat, ...), or None where its search gives up
        try:
            return robots(beat, *args, **options)
        except (Unresolved, RuntimeError):
            return None

    def cleared_further(beat):
        """Where the robots' limits differ and the per-robot result failed its proof: searched again with
        every lead point cleared of the follower's path FOLLOW_STEPS on (cleared_leads), and with its ladders
        joined across limits (robots.time_robots' ladders="across", where that joins other robots); the
        sooner in all of those proven (reference, proof), else None. Only then: on the replans that proved,
        the cleared search settled less often, and the joined one ran a weakened robot's partners at its pace."""
        found = None
        for options in (dict(follow_steps=FOLLOW_STEPS), dict(ladders="across")):
            ref = attempt(beat, **options)
            proof = None if ref is None else proof_of(ref)
            if proof and proof["ok"] and (found is None or _sooner((ref, proof), found)):
                found = (ref, proof)
        return found

    def passages(paths, most=None):  # the plan's close pairs, zones flipped where it pays (reorder.py)
        free = [free_profile(p) if p.q is not None else None for p in paths]

        def reach(i, s):
            return None if free[i] is None else free[i].reach(s)

        s_grid = np.stack([p.s_grid for p in paths])
        oriented, pays = reordered(pairs(), grid_positions, s_grid, reach, v_max, clear_m, most)
        if pays == 0 or (most is not None and pays <= most):  # (the plan's order, or every flip: searched)
            raise Unresolved("no zone to flip but those searched")
        return oriented

    def reordered_result(beat):
        """The per-robot result with zones flipped where it pays (robots of different limits), its proof;
        None where no zone is, the search gives up or the proof fails."""
        if n > GROUPS_MAX:
            return None
        try:
            pairs()
        except UserError:  # (more close pairs than may be listed)
            return None
        # Zones are flipped pair by pair, so flips can close a cycle (a robot waits for one that waits for
        # it): then the one flip that shortens the longest wait most, alone. Each on the plain budget: a
        # search that fails spends it all, and the plan's order has had HETEROGENEOUS_BUDGET × it.
        for most in (None, 1):
            ref = attempt(beat, functools.partial(passages, most=most), REORDER_BUDGET)
            if ref is not None:
                break
        else:
            return None
        proof = proof_of(ref)
        return (ref, proof) if proof["ok"] else None

    def weakened(primary, why):
        """Robots of different limits: the per-robot result `primary` (None where its search gave up),
        kept where it is proven and its robots finish sooner in all than on the best clock; where it failed
        its proof, searched again with its lead points cleared further (cleared_further); then the zones
        re-ordered (reordered_result), kept where its robots finish sooner in all than what was kept. None
        kept: the best clock, with `why`."""
        beat, kept = slack * makespan(clock()[0]) + control_dt, None
        if primary is not None and primary.finish_times().sum() >= clock()[0].finish_times().sum():
            why = "robots timing not sooner in all than one clock"
        elif primary is not None:
            proof = proof_of(primary)
            if proof["ok"]:
                kept = (primary, proof)
            else:
                why, kept = f"{timing} timing failed its proof", _sooner(cleared_further(beat), clock())
        kept = _sooner(reordered_result(beat), kept or clock()) or kept
        return _with_info(*kept, bound, timing, None) if kept else best_clock(why)

    def by_groups():
        """Where the robots' limits differ: each interaction group (robots that never come near another
        group's, at any times) timed on its own by this chain, so only a weakened robot's own group can fall
        back to a clock at its limit, and the others' clocks and searches are their own; None where there
        is one group, the result is unproven or slower than the team's clock (× HETEROGENEOUS_SLACK).
        Measured: a replan of a highway with one robot at 0.3 m/s had two groups of 3; the team's search
        gave up on the slowed robot's and the team clock took the other three to 0.3 m/s too
        (docs/closed_loop_maps.md, seventeenth session); where it settles, the far group's robots
        finished up to 0.5 s later than timed on their own (eighteenth session)."""
        if not mixed or n > GROUPS_MAX:
            return None
        try:
            groups = interaction_groups(grid_positions, distance, pairs())
        except UserError:  # (more close pairs than may be listed)
            return None
        if len(groups) < 2:
            return None
        ref = time_groups(plan, groups, control_dt, lambda sub, rows: time_plan(
            sub, limits, control_dt, None if v0 is None else v0[rows], waypoint_tolerance, segments, "robots", v_max[rows]
        ))  # fmt: skip
        if makespan(ref) > HETEROGENEOUS_SLACK * makespan(clock()[0]) + control_dt:
            return None
        proof = proof_of(ref)
        if not proof["ok"]:
            return None
        why = f"robots of different limits: timed per interaction group ({len(groups)} groups)"
        return _with_info(ref, proof, bound, timing, why)

    def online():  # the online timing (online.py) where it is proven and beats the best clock
        clock_makespan = makespan(clock()[0])
        try:
            ref = time_online(spline, grid, limits, v_max, control_dt, v0, pairs(), slack * clock_makespan
                              + control_dt, deviation())  # fmt: skip
        except (Unresolved, RuntimeError) as e:
            return best_clock(f"online timing gave up: {e}")
        if slack == 1.0 and makespan(ref) > clock_makespan:
            return best_clock("online timing not faster")
        proof = proof_of(ref)
        if not proof["ok"]:
            return best_clock("online timing failed its proof")
        return _with_info(ref, proof, bound, timing, None)

    if timing == "online":
        return online()
    grouped = by_groups() if timing == "robots" else None
    if grouped is not None:
        return grouped
    try:
        if timing == "release":
            return best_clock(None if clock()[1] else "release timing not proven faster: team timing")
        if timing == "planned":
            if planned():
                return _with_info(*planned(), bound, timing, None)
            return best_clock("the plan's own clock breaks the limits or the proof")
        if timing == "groups":
            groups = interaction_groups(grid_positions, distance, pairs())
            if len(groups) == 1:
                return team_result("all robots interact: one group (team timing)")
            ref = time_groups(plan, groups, control_dt, team_timer(limits, v_max, control_dt, v0, waypoint_tolerance, segments))
        else:
            # Per-robot timing is not always faster than one clock: it gives up as soon as some robot
            # would finish after the best clock's makespan × slack (then that clock is used).
            clock_makespan = makespan(clock()[0])
            try:  # (+ one control step: the clock's makespan is on the samples, a profile's is not)
                ref = robots(slack * clock_makespan + control_dt)
            except Unresolved:
                # An unproven clock is no fallback: then search without that limit. (Proven lazily,
                # only here: when the search wins the team proof is never needed.)
                if clock()[1] or team_proof()["ok"]:
                    raise
                ref = robots(10 * max(bound, plan.seconds) + 10)
    except (Unresolved, RuntimeError) as e:
        if mixed and timing == "robots":
            return weakened(None, f"{timing} timing gave up: {e}")
        return best_clock(f"{timing} timing gave up: {e}")
    # (robots of different limits: a later makespan is kept for the robots that finish sooner, not for none)
    if timing == "robots" and mixed:
        return weakened(ref, None)
    if timing == "robots" and ref.finish_times().max() > clock_makespan:
        return best_clock("robots timing not faster than one clock")
    proof = proof_of(ref)
    if not proof["ok"]:
        return best_clock(f"{timing} timing failed its proof")
    return _with_info(ref, proof, bound, timing, None)


def _sooner(candidate, than):
    """candidate ((reference, proof) or None) where its robots finish sooner in all than `than`'s
    reference (a (reference, proof) pair), else None."""
    if candidate is None or candidate[0].finish_times().sum() >= than[0].finish_times().sum():
        return None
    return candidate


MAX_SEGMENTS = 4096  # far more stretches than any plan's knot intervals need (a guard against allocations)


def _check_options(control_dt, waypoint_tolerance, segments) -> None:
    """One-line errors for option values that would raise deep inside or allocate without bound."""
    if not isinstance(control_dt, (int, float, np.floating)) or not 1e-4 <= float(control_dt) <= 1.0:
        raise UserError(f"control_dt must be a number of seconds in [0.0001, 1], got {control_dt!r}")
    if not isinstance(waypoint_tolerance, (int, float, np.floating)) or not 0.0 <= float(waypoint_tolerance) <= 1.0:
        raise UserError(f"waypoint_tolerance must be a distance in [0, 1] m, got {waypoint_tolerance!r}")
    if segments is not None and (
        isinstance(segments, bool) or not isinstance(segments, (int, np.integer)) or not 1 <= segments <= MAX_SEGMENTS
    ):
        raise UserError(f"segments must be None or an integer in 1..{MAX_SEGMENTS}, got {segments!r}")


def interaction_grid(fitted, plan_min: float):
    """(grid, grid_positions (N, G, 2), distance): the fitted team spline (team_spline's triple) sampled
    every half knot step, and the distance under which two of those samples interact."""
    positions, tau, spline = fitted
    n = positions.shape[0]
    grid = np.linspace(0.0, float(tau[-1]), 2 * (len(tau) - 1) + 1)
    grid_positions = spline(grid).reshape(len(grid), n, 2).transpose(1, 0, 2)
    step = float(norm2d(np.diff(grid_positions, axis=1)).max()) if len(grid) > 1 else 0.0
    # Conflicts / interactions: closer than the plan minimum (capped) + a pad + one grid step (what a
    # robot moves between grid samples). Measured: with the proof's −5 cm instead, pairs slip below it.
    distance = (
        (min(plan_min, INTERACTION_M) if np.isfinite(plan_min) else INTERACTION_M) + CONFLICT_PAD_M + step
    )
    return grid, grid_positions, distance


def _with_info(ref: Reference, proof: dict, bound: float, requested: str, fallback) -> Reference:
    makespan = float(ref.finish_times().max()) if ref.n_robots else 0.0
    info = {
        "requested": requested,
        "fallback": fallback,
        "lower_bound_s": bound,
        "makespan_over_lower_bound": makespan / bound if bound > 0 else None,
        "proof": proof,
    }
    return replace(ref, info=info)


def _time_robots(plan, spline, grid, limits, v_max, control_dt, v0, give_up, deviation, precedence, budget_scale,
                 ladders="same"):  # fmt: skip
    """The per-robot reference: precedence(paths) makes the search's Constraints for the paths fitted here
    (called only once no robot alone is too slow)."""
    scale = 1.0
    fits = PathFits(spline, grid)  # (the paths' fits do not depend on the limits: made once)
    alone_too_slow(fits, v_max, limits.a_max, limits.j_max, v0, give_up)
    for _attempt in range(4):
        v, a, j = v_max * scale, limits.a_max * scale**2, limits.j_max * scale**3
        paths = fits.paths(v, a, j, v0, sampled=False)  # (sampled below, where the search settles)
        regroup = Regroup(fits, grid, v, a, j, v0)
        profiles = time_robots(  # (the records made only once no robot alone is too slow)
            paths, functools.partial(precedence, paths), give_up, regroup=regroup, budget_scale=budget_scale,
            ladders=ladders,
        )  # fmt: skip
        paths = regroup.sample_paths(fits.sampled(paths))
        t, pos, vel, acc = sample_robots(paths, profiles, control_dt)
        ref = Reference.sampled(t, pos, vel, acc, control_dt, "robots", deviation + max(p.fit_error for p in paths))
        worst = max(limit_ratios(ref, v_max, limits.a_max, limits.j_max).values())
        if worst <= 1.0 + 1e-6:  # float noise of ruckig's own profiles at the limits
            break
        scale *= worst ** (-1.0 / 3.0) * 0.98  # the samples overshoot a little: shrink and redo
    return ref


def proven_makespan_s(plan: Plan, limits: Limits, **options) -> float:
    """The makespan of `time_plan(plan, limits, **options)`, inf when that reference is not proven: the
    figure planners rank candidate plans by (the diffusion polish, its draws, prioritized-astar's orders)."""
    ref = time_plan(plan, limits, **options)
    return float(ref.finish_times().max()) if ref.info["proof"]["ok"] else float("inf")


__all__ = ["TIMINGS", "Reference", "proven_makespan_s", "time_plan", "time_team"]
