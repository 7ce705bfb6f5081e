"""Closed loop (receding horizon): plan → time → execute one replan period → read the simulated state →
replan from it, with the unexecuted remainder of the last plan as the prior → ... until every working
robot is at its goal or the time limit passes.

- Hand-over is seamless: each new reference starts at the robots' current positions and velocities
  (`time_plan(..., initial_velocity=)`), followed from the current sim time; physics never stops.
- The prior is the last plan, each robot's part shifted by the *plan* time that robot has executed so far
  (the per-robot timing moves robots at their own paces, the ruckig phase slower than the plan: stretch,
  ramp-up), which is read off the reference itself (`plan_index_reached`), then held at its last
  waypoint to fill the horizon, with every waypoint masked.
  It keeps the team in the coordination mode it was in; `mode_change` in each replan record says
  whether some pair's passing side (sign of r × ṙ at the pair's closest approach) flipped anyway.
- Stopped robots (event `stop`) are done: they leave the planning problem and become circular
  obstacles of radius robot_radius at their positions. Appeared obstacles join the planner's world.
  A speed-limited robot gets its own speed limit in the timing (LoopConfig.timing "robots", the
  default): it delays only the robots that must yield to it; with "team" everyone runs at its speed.
- Goals farther than one horizon can reach are no special case: each plan goes as far as it goes.
- Robots within CAPTURE_M (0.5 m) of their goals leave the planning and run straight in (ruckig), being
  obstacles to the others meanwhile (discs of the planner's `captured_radius` at their position and
  goal; once at their goals, full-size discs, like failed robots). With the planner's `timing_speedup`
  this keeps the loop from closing in on its goals only geometrically (each fresh plan wandering near
  the goal).
- On a map (the scenario has obstacles of its own) the prior is `anchored`: the planner keeps to it
  where nothing needs otherwise (the diffusion planner holds it as a route, as it holds a planner's plan,
  where it clears the obstacles, and its refine keeps to it: REPLAN_ANCHOR). Free to leave it, replans
  cut walls and were refused, and each replan's refine pulled the first waypoints back from a wall the
  robot started near, the next replan again: robots crept in place (docs/closed_loop_maps.md, sixteenth
  session).
- The prior mask guides every waypoint: with K = 30 of the model's 60 swap-4 had not converged after 40 s
  of sim time; with all 60 it finished with 0 mode changes. A longer plan (on a map the planner follows a
  prior plan, with more waypoints) keeps every waypoint too: 60 of them left the replans free to cut the
  walls between.
- What is specific to a planner comes from its `loop_hints` (simplan.protocol.LoopHints): whether it
  takes the prior, the timing speed-up, the captured robots' radius. Planners without hints get no
  prior, plans timed as planned, full-size captured robots.

Every plan passes the exact swept check (simplan.feasibility, against the sub-problem's radius, obstacles
and captured discs) before the loop switches to it; a plan that fails is not followed: the loop keeps the
last reference (or holds still before the first) and tries again next period (`rejected_infeasible`).
Where that remainder is itself blocked by what changed (a robot that failed, an obstacle that appeared),
a refused replan is first made again without the prior (`fresh_plans`): on a map the planner's own
space-time prior then routes the others around the blockage instead of through a wall.

Success is simplan.outcome's one rule (stopped robots' goals do not count). The planning wall time is
measured per replan; physics pauses meanwhile.
"""

from __future__ import annotations

import time as _time
from dataclasses import dataclass, replace

import numpy as np

from simplan.errors import UserError
from simplan.execution import Execution
from simplan.feasibility import check_plan, describe
from simplan.geometry import Circle
from simplan.outcome import build_report
from simplan.plan import Plan
from simplan.prior import Prior, straight_line, uniform_sparse_mask
from simplan.protocol import LoopHints, loop_hints, plans_grid_solutions
from simplan.scenario import Scenario
from simplan.timing import Reference, time_plan

GOAL_TOLERANCE = 0.1  # m: a robot is at its goal (also the loop's stop condition)
SETTLE_S = 1.0  # s of physics after the last reference ends, for the robots to settle
CAPTURE_M = 0.5  # m from its goal: a robot leaves the planning and runs straight in
REACH_PAD_M = 0.05  # m: beyond v_max × the time since the last plan, how far along it a robot is looked for


@dataclass(frozen=True)
class LoopConfig:
    """The closed loop's knobs that callers change (CLI options, benches)."""

    replan_period: float = 1.0  # sim seconds between replans
    time_limit: float = 60.0  # sim seconds before giving up
    replan_on_events: bool = False  # also replan one control step after each scenario event
    safety_filter: bool = False  # the CBF safety filter (controllers/safety.py) before the actuators
    timing: str = "robots"  # simplan.timing method of every reference (robots: a slowed robot delays only
    # the robots that must yield to it; team: everyone at the slowest robot's speed)

    def __post_init__(self):
        if not (self.replan_period > 0 and self.time_limit > 0):
            raise ValueError("replan_period and time_limit must be > 0")


@dataclass
class ClosedLoopResult:
    """report.json of the run, the first plan (None when nothing needed planning) and the replan records
    (also report["replans"]); the first plan's reference and the whole run's Execution (tracks, contacts)."""

    report: dict
    first_plan: Plan | None
    replans: list[dict]
    first_reference: Reference | None = None
    execution: Execution | None = None


def _at_index(values: np.ndarray, x: np.ndarray) -> np.ndarray:
    """values (N, T, ...) at fractional indices x (N, G) in [0, T − 1], linear between waypoints."""
    n, t_src = values.shape[:2]
    i = np.minimum(np.floor(x).astype(int), t_src - 2) if t_src > 1 else np.zeros(x.shape, int)
    f = (x - i).reshape(x.shape + (1,) * (values.ndim - 2)) if t_src > 1 else np.zeros(x.shape + values.shape[2:])
    j = np.minimum(i + 1, t_src - 1)
    rows = np.arange(n)[:, None]
    return values[rows, i] + f * (values[rows, j] - values[rows, i])


def shifted_remainder(positions: np.ndarray, shift, horizon: int | None = None) -> np.ndarray:
    """(N, T', 2) plan → (N, T, 2): waypoint j of robot i's result is its plan at fractional index
    shift[i] + j (linear between waypoints; `shift` one float for all, or one per robot), held at the
    last waypoint past the plan's end."""
    positions = np.asarray(positions, float)
    n, t_src, _ = positions.shape
    horizon = t_src if horizon is None else int(horizon)
    shift = np.broadcast_to(np.asarray(shift, float), (n,))
    return _at_index(positions, np.clip(shift[:, None] + np.arange(horizon), 0.0, t_src - 1))


def plan_index_reached(plan_positions: np.ndarray, where: np.ndarray, reach_m) -> np.ndarray:
    """Each robot's fractional waypoint index (its plan time / dt) that its reference has reached, fitted
    to `where` (N, 2): per robot, since the per-robot timing moves each at its own pace (one team index
    fitted to all at once put a slowed robot's remainder ahead of it and the others' behind them, and a
    map's anchored replan held them back there: docs/closed_loop_maps.md, seventeenth session). Searched
    up to where the plan's path is `reach_m` long (N, or one for all: how far the robot can have gone),
    so a path that comes back near a point is not read ahead."""
    pts = np.asarray(plan_positions, float)
    n, t_src, _ = pts.shape
    steps = np.linalg.norm(np.diff(pts, axis=1), axis=-1)  # (N, T − 1)
    arc = np.concatenate([np.zeros((n, 1)), np.cumsum(steps, axis=1)], axis=1)
    reach = np.broadcast_to(np.asarray(reach_m, float), (n,))
    # (the grid only as far as some robot can be: a long plan's whole length would be N × 50 T samples)
    hi = float(min(t_src - 1, max(np.searchsorted(arc[r], reach[r], side="right") for r in range(n))))
    count = max(2, int(hi / 0.02) + 1)
    grid = np.broadcast_to(np.linspace(0.0, hi, count), (n, count))
    err = ((_at_index(pts, grid) - np.asarray(where, float)[:, None]) ** 2).sum(axis=-1)  # (N, G)
    err[_at_index(arc, grid) > reach[:, None]] = np.inf  # (never index 0)
    return grid[0, np.argmin(err, axis=1)]


def masked_prior(traj: np.ndarray, k: int) -> Prior:
    """The closed loop's prior: `traj` (N, T, 2) with K waypoints spread evenly as its mask."""
    mask = uniform_sparse_mask(traj.shape[1], min(max(int(k), 1), traj.shape[1]))
    return Prior(
        traj, np.broadcast_to(mask, traj.shape[:2]).copy(), f"closed-loop-remainder:uniform-sparse:{k}"
    )


def passing_sides(traj: np.ndarray, near_m: float) -> np.ndarray:
    """(N, N) sign of r × ṙ (r = p_j − p_i) at each pair's closest approach; 0 for pairs that never
    come within near_m (they do not interact) or do not turn."""
    traj = np.asarray(traj, float)
    n, t, _ = traj.shape
    out = np.zeros((n, n), int)
    for a in range(n):
        r = traj[a + 1 :] - traj[a]  # (M, T, 2)
        d = np.linalg.norm(r, axis=-1)
        k = d.argmin(axis=1)
        lo, hi = np.maximum(k - 1, 0), np.minimum(k + 1, t - 1)
        m = np.arange(len(r))
        rdot = r[m, hi] - r[m, lo]
        cross = r[m, k, 0] * rdot[:, 1] - r[m, k, 1] * rdot[:, 0]
        sign = np.where((d[m, k] < near_m) & (np.abs(cross) > 1e-6), np.sign(cross), 0).astype(int)
        out[a, a + 1 :], out[a + 1 :, a] = sign, sign
    return out


def mode_flips(prev_traj, new_traj, near_m: float) -> int:
    """How many pairs pass each other on the other side in new_traj than in prev_traj (same robots)."""
    a, b = passing_sides(prev_traj, near_m), passing_sides(new_traj, near_m)
    return int(np.triu((a != 0) & (b != 0) & (a != b), 1).sum())


def _straight_reference(starts, goals, limits, control_dt, v0, v_max=None, timing="team") -> Reference:
    """Time-optimal straight runs start → goal (ruckig at the limits), from the current velocities."""
    line = starts[:, None] + np.linspace(0.0, 1.0, 20)[None, :, None] * (goals - starts)[:, None]
    plan = Plan(positions=line, dt=0.005)
    return time_plan(plan, limits, control_dt, initial_velocity=v0, timing=timing, robot_v_max=v_max)


def _full_reference(parts: list[tuple[list[int], Reference]], hold: np.ndarray, control_dt: float):
    """The team reference: each (robots, reference) part's rows, everyone else held at `hold` (N, 2);
    parts shorter than the longest hold their last (resting) sample."""
    s = max([len(ref.t) for _, ref in parts] + [1])
    pos = np.repeat(hold[:, None], s, axis=1)
    vel, acc = np.zeros_like(pos), np.zeros_like(pos)
    for rows, ref in parts:
        k = len(ref.t)
        pos[rows, :k], vel[rows, :k], acc[rows, :k] = ref.positions, ref.velocities, ref.accelerations
        pos[rows, k:] = ref.positions[:, -1:]
    stretch = max([ref.stretch for _, ref in parts] + [1.0])
    dev = max([ref.max_path_deviation_m for _, ref in parts] + [0.0])
    t = np.arange(s) * control_dt
    return Reference(t, pos, vel, acc, control_dt, stretch, float(t[-1]), dev)


# ---------------------------------------------------------------- the loop


def run_closed_loop(
    scenario: Scenario,
    planner,
    config: LoopConfig = LoopConfig(),
    *,
    seed: int = 0,
    video=None,
    log=None,
) -> ClosedLoopResult:
    """Run the receding-horizon loop in MuJoCo (see module docstring).

    video: None, a path, or an on_frame recorder. log: optional callable(str) for progress lines.
    """
    from controllers.safety import SafetyFilter
    from simplan.render import recording
    from simplan.sim import Simulation

    if plans_grid_solutions(planner):  # the replanning problems are off-cell states: refused before the sim
        raise UserError(
            f"closed loop: planner '{getattr(planner, 'name', type(planner).__name__)}' plans on grid cells and "
            "cannot replan from the robots' simulated states, which lie off the cell centres; run it open "
            "loop (without --closed-loop)"
        )
    hints = loop_hints(planner)
    sim = Simulation(scenario, safety=SafetyFilter() if config.safety_filter else None)
    n = scenario.n_robots
    replans: list[dict] = []
    rejected: list[dict] = []  # replans that failed the exact plan check (not followed)
    first_rejected = None  # (plan, wall): reported as the plan when no plan was ever followed
    captured: set[int] = set()
    last = None  # (team reference, its start time)
    first = None  # (plan, reference, wall) of the first plan, for the report's plan/timing sections
    prev = None  # (plan, active, reference, t0)
    done, reason = False, "time limit"
    with recording(video) as recorder:
        while sim.time < config.time_limit - 1e-9:
            if sim.unstable is not None:
                reason = "physics unstable"
                break
            now, pos, vel = sim.time, sim.positions(), sim.velocities()
            stopped = sim.events.stopped
            active = [i for i in range(n) if i not in stopped]
            err = np.linalg.norm(pos - scenario.goals, axis=-1)
            if not active or all(err[i] <= GOAL_TOLERANCE for i in active):
                done, reason = True, "all working robots at their goals"
                break
            # Captured robots (near their goals) run straight in; pushed far off, they are released.
            captured = {
                i for i in active if err[i] <= CAPTURE_M or (i in captured and err[i] <= 2 * CAPTURE_M)
            }
            planned = [i for i in active if i not in captured]
            own_v = np.array(
                [min(scenario.limits.v_max, sim.events.speed_limits.get(i, np.inf)) for i in range(n)]
            )
            limits = replace(
                scenario.limits,
                v_max=min(
                    [scenario.limits.v_max] + [v for i, v in sim.events.speed_limits.items() if i in active]
                ),
            )
            parts, wall, prior, shift, flips, fresh, use_prior = [], 0.0, None, None, None, False, False
            if planned:
                sub = _sub_scenario(scenario, sim, now, pos, planned, captured, limits, hints)
                if prev is not None:  # also for planners without priors: it tells mode changes
                    prior, shift = _remainder_prior(prev, now, pos, scenario.goals, planned, scenario.limits.v_max)
                    # on a map the replan keeps to it where nothing needs otherwise: a replan free to
                    # leave it backed away from walls it started near, again every period (a livelock)
                    prior = replace(prior, anchored=bool(scenario.obstacles))
                wall0 = _time.perf_counter()
                # (a seed per attempt: a refused replan tried again from the same state with the same seed
                # is the same plan, refused again: swap-32's first plan, for 60 s)
                attempt = seed + len(replans) + len(rejected)
                use_prior = prior is not None and hints.uses_prior
                plan = planner.plan(sub, seed=attempt, prior=prior) if use_prior else planner.plan(sub, seed=attempt)
                check = check_plan(plan.positions, sub, plan.dt)
                # A replan that keeps to a remainder now blocked by a failed robot or a new obstacle may
                # find no way around it (a robot failed in a door: every replan cut a wall, 89 refused):
                # then once more from scratch, the planner's own prior (docs/closed_loop_maps.md).
                if (
                    not check["feasible"]
                    and use_prior
                    and _remainder_blocked(prior.trajectory, prev[0].dt, sub, scenario, sim, pos, captured)
                ):
                    again = planner.plan(sub, seed=attempt)
                    again_check = check_plan(again.positions, sub, again.dt)
                    if again_check["feasible"]:
                        plan, check, fresh = again, again_check, True
                wall = _time.perf_counter() - wall0
                if not check["feasible"]:  # never switch to a plan that fails its own check
                    rejected.append({"time_s": round(now, 4), "violations": check["violation_count"]})
                    if first_rejected is None:
                        first_rejected = (plan, wall)
                    if log:
                        log(f"  t={now:5.2f} s  replan rejected: {describe(check)}")
                    if last is None:  # nothing to keep following: hold still until a feasible replan
                        sim.follow(_full_reference([], pos, sim.control_dt))
                    sim.run_until(min(now + config.replan_period, config.time_limit), on_frame=recorder)
                    continue
                # Timed on a faster clock (dt / speedup) where the planner asks for it: ruckig never
                # speeds a plan up. One team-wide time scale keeps the coordination; the limits then
                # set the actual speed.
                fast = Plan(positions=plan.positions, dt=plan.dt / hints.timing_speedup, info=plan.info)
                ref = time_plan(
                    fast,
                    scenario.limits,
                    sim.control_dt,
                    initial_velocity=vel[planned],
                    timing=config.timing,
                    robot_v_max=own_v[planned],
                )
                parts.append((planned, ref))
                if prior is not None:
                    flips = mode_flips(prior.trajectory, plan.positions, near_m=4 * scenario.robot_radius)
                if first is None:
                    first = (plan, ref, wall)
            if captured:
                rows = sorted(captured)
                straight = _straight_reference(
                    pos[rows],
                    scenario.goals[rows],
                    scenario.limits,
                    sim.control_dt,
                    vel[rows],
                    own_v[rows],
                    config.timing,
                )
                parts.append((rows, straight))
            team_ref = _full_reference(parts, pos, sim.control_dt)
            sim.follow(team_ref)
            last = (team_ref, now)
            replans.append(
                {
                    "time_s": round(now, 4),
                    "wall_seconds": wall,
                    "mode_change": bool(flips),
                    "mode_flips": flips or 0,
                    "robots_planned": len(planned),
                    "robots_captured": len(captured),
                    "prior": prior.spec if use_prior else None,
                    "plan_index_shift": None if shift is None else [float(x) for x in shift],
                    "fresh_plan": fresh,
                    "duration_s": team_ref.duration_s,
                    "stretch": team_ref.stretch,
                }
            )
            prev = (fast, planned, team_ref, now) if planned else None
            if log:
                log(
                    f"  t={now:5.2f} s  replan {len(replans)}: {len(planned)} planned, {len(captured)} captured, "
                    f"{wall:.2f} s wall, stretch {team_ref.stretch:.2f}"
                    + (f", {flips} pair(s) switched sides" if flips else "")
                    + (", planned afresh: the last plan is blocked" if fresh else "")
                )
            t_next = now + config.replan_period
            if config.replan_on_events and sim.events.next_time < t_next:
                t_next = max(sim.events.next_time + sim.control_dt, now + sim.control_dt)
            sim.run_until(min(t_next, config.time_limit), on_frame=recorder)
        if done and last is not None:  # let the last reference finish and the robots settle
            end = last[1] + last[0].duration_s + SETTLE_S
            sim.run_until(min(max(end, sim.time), config.time_limit), on_frame=recorder)
    execution = sim.execution(GOAL_TOLERANCE)
    ex = execution.to_dict()
    working = [i for i in range(n) if i not in sim.events.stopped]
    walls = [p["wall_seconds"] for p in replans]
    summary = {
        "replan_period_s": config.replan_period,
        "time_limit_s": config.time_limit,
        "replan_on_events": config.replan_on_events,
        "prior_to_planner": hints.uses_prior,
        "ended": reason,
        "replans": len(replans),
        "rejected_infeasible": rejected,
        "mode_changes": sum(p["mode_change"] for p in replans),
        "fresh_plans": sum(p["fresh_plan"] for p in replans),
        "replan_wall_seconds": {
            "total": float(sum(walls)),
            "mean": float(np.mean(walls)) if walls else None,
            "max": float(max(walls)) if walls else None,
        },
        "stopped_robots": sorted(sim.events.stopped),
        "working_robots_reached": int(sum(ex["reached"][i] for i in working)),
        "working_robots": len(working),
    }
    if first is None and first_rejected is not None:  # the report shows the plan that was refused
        plan, wall = first_rejected
        first = (plan, time_plan(plan, scenario.limits, sim.control_dt), wall)
    plan, ref, wall = first if first is not None else (None, None, None)
    report = build_report(
        scenario,
        getattr(planner, "name", type(planner).__name__),
        seed,
        execution=ex,
        plan=plan,
        plan_scenario=None if plan is None else _first_scenario(scenario, plan),
        plan_wall_s=wall,
        timing=ref.to_dict() if ref is not None else None,
        video=video if video is not None and not callable(video) else None,
        closed_loop=summary,
        replans=replans,
    )
    return ClosedLoopResult(report, plan, replans, ref, execution)


def _sub_scenario(scenario, sim, now, pos, planned, captured, limits, hints: LoopHints) -> Scenario:
    """The planning problem now: the planned robots from where they are; stopped robots (full size),
    appeared obstacles and captured robots (at their position and goal) as obstacles."""
    r = scenario.robot_radius
    captured_r = r if hints.captured_radius is None else hints.captured_radius
    parked = _parked(scenario, pos, captured)
    obstacles = tuple(scenario.obstacles) + _world_changes(scenario, sim, pos, parked)
    running_in = sorted(captured - parked)
    obstacles += tuple(Circle(tuple(p), captured_r) for i in running_in for p in (pos[i], scenario.goals[i]))
    return Scenario(
        name=f"{scenario.name}@{now:.2f}s",
        starts=pos[planned],
        goals=scenario.goals[planned],
        robot_radius=r,
        obstacles=obstacles,
        limits=limits,
    )


def _parked(scenario: Scenario, pos, captured) -> set:
    """The captured robots at their goals (within GOAL_TOLERANCE): there they stay."""
    return {i for i in captured if np.linalg.norm(pos[i] - scenario.goals[i]) <= GOAL_TOLERANCE}


def _world_changes(scenario: Scenario, sim, pos, parked: set) -> tuple:
    """What the world has gained since the start: the obstacles that appeared, and as discs of
    robot_radius where they stand the robots that failed and those `parked` at their goals (_parked)
    (a 0.1 m disc there let a plan thread a gap beside one that the robot and its safety filter could
    not, and it waited 60 s: docs/closed_loop_maps.md, seventeenth session)."""
    appeared = tuple(sim.events.obstacles[len(scenario.obstacles) :])
    still = sorted(set(sim.events.stopped) | parked)
    return appeared + tuple(Circle(tuple(pos[i]), scenario.robot_radius) for i in still)


def _remainder_blocked(traj: np.ndarray, dt: float, sub: Scenario, scenario: Scenario, sim, pos, captured: set) -> bool:
    """Whether the last plan's remainder `traj` (waypoints dt apart) runs into what the world has gained
    since the start: obstacles that appeared, robots that failed or parked (the exact swept check against
    those alone; the map's own obstacles the last plan cleared)."""
    changed = _world_changes(scenario, sim, pos, _parked(scenario, pos, captured))
    if not changed:
        return False
    return not check_plan(traj, replace(sub, obstacles=changed), dt)["feasible"]


def _remainder_prior(prev, now, pos, goals, planned, v_max: float) -> tuple[Prior, np.ndarray]:
    """The last plan from where each robot's reference is now on (robots it did not plan: straight lines),
    as the prior; and the plan index each robot of the last plan reached (looked for within v_max × the
    time since)."""
    p_plan, p_rows, p_ref, p_t0 = prev
    elapsed = now - p_t0
    at = p_ref.sample(elapsed)[0][p_rows]
    shift = plan_index_reached(p_plan.positions, at, v_max * elapsed + REACH_PAD_M)
    rest = shifted_remainder(p_plan.positions, shift, p_plan.horizon)
    fill = straight_line(pos, goals, p_plan.horizon)
    traj = np.stack([rest[p_rows.index(i)] if i in p_rows else fill[i] for i in planned])
    return masked_prior(traj, traj.shape[1]), shift  # (every waypoint)


def _first_scenario(scenario: Scenario, plan: Plan) -> Scenario:
    """The scenario the first plan was made for (all robots, unless some were stopped or captured at
    t = 0), for its plan metrics."""
    if plan.n_robots == scenario.n_robots:
        return scenario
    return replace(scenario, starts=plan.positions[:, 0], goals=plan.positions[:, -1])
