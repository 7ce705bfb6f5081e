"""Partial trajectory priors (paper Sec. IV-D, V-B): a trajectory plus a mask of the waypoints it guides.

Priors are built in world metres; the sampler maps them into the data frame. Kinds:
  none                  no prior (pure cost guidance)
  uniform-sparse:K      straight line start→goal cut into T waypoints, K of them spread evenly
  prefix-ratio:R        the same line, its first R·T waypoints (R in [0, 1])
  file:PATH[:K]         a user trajectory (.npz with positions (N, T', 2) metres), resampled to T
  planner:NAME[:K]      another registered planner's plan (e.g. orca, straight), resampled to T
  first-feasible:A|B    the first of these planners' plans that passes the exact plan check (every
                        waypoint; NAME@key=value+key=value passes integer options)
For file and planner priors K (default: every waypoint) picks the masked waypoints evenly.
"""

from __future__ import annotations

import numpy as np

from simplan.errors import UserError
from simplan.limits import short
from simplan.plan import load_plan
from simplan.prior import (
    Prior,
    prefix_ratio_mask,
    resample_in_time,
    straight_line,
    uniform_sparse_mask,
)
from simplan.scenario import Scenario


def _split_k(rest: str, spec: str, horizon: int) -> tuple[str, np.ndarray]:
    """'PATH' or 'PATH:K' → (PATH, mask)."""
    head, sep, tail = rest.rpartition(":")
    if sep and tail.isdigit():
        return head, uniform_sparse_mask(horizon, int(tail))
    return rest, np.ones(horizon, bool)


WAYPOINT_STEP_M = 0.2  # long plan priors: one waypoint per this much motion at full speed


def long_horizon(model_horizon: int, plan) -> int:
    """Waypoints for a prior plan: the model's horizon, or, for a longer task, one per WAYPOINT_STEP_M of
    motion at the plan's top speed (never more than the plan has), rounded up to a multiple of 4 (the
    U-Net's two halvings), so a long space-time plan is followed step by step instead of being cut to
    60 corners."""
    p = plan.positions
    speed = float(np.linalg.norm(np.diff(p, axis=1), axis=-1).max()) / plan.dt
    wanted = min(p.shape[1], int(np.ceil(plan.seconds * max(speed, 1e-9) / WAYPOINT_STEP_M)) + 1)
    return max(model_horizon, -(-wanted // 4) * 4)


REPAIRABLE_DEPTH_M = 0.1  # a prior plan this close to feasible is kept: the refine's hard hinges repair it


def _planner_spec(name: str) -> tuple[str, dict]:
    """`NAME@opt=VALUE+opt=VALUE` → (NAME, {opt: number}); the planner itself checks each option's range."""
    planner, _, opts = name.partition("@")
    options = {}
    for item in filter(None, opts.split("+")):
        key, eq, value = item.partition("=")
        try:
            number = float(value)
        except ValueError:
            number = None
        if not (key and eq) or number is None:
            raise UserError(f"prior planner {short(name)}: expected NAME@option=NUMBER+option=NUMBER, got {short(item)}")
        options[key] = int(number) if number.is_integer() and "." not in value else number
    return planner, options


def first_feasible_plan(names: list[str], scenario: Scenario, seed: int):
    """Plan with each named planner in turn; the first plan that ends at every goal and passes the exact
    check — or misses it by at most REPAIRABLE_DEPTH_M (ORCA in a crowd of 100: 49 pairs 1–6 cm short,
    every one repaired by the refine) — so a slower planner later in the list is only run when it is
    needed. Else the one that leaves the fewest robots short of their goals, then the shallowest. A planner
    that refuses the scene (UserError: e.g. a map too large for its grid) is skipped; when every one
    does, the last refusal is raised."""
    from simplan.feasibility import check_plan
    from simplan.registry import make_planner

    best, refused = None, None
    for name in names:
        planner, options = _planner_spec(name)
        try:
            plan = make_planner(planner, **options).plan(scenario, seed=seed)
        except UserError as e:  # e.g. a map too large for this planner's grid: the next one may do
            refused = e
            continue
        check = check_plan(plan.positions, scenario, plan.dt)
        unreached = int((np.linalg.norm(plan.positions[:, -1] - scenario.goals, axis=-1) > 0.1).sum())
        depth = max(check["worst_robot_depth_m"], check["worst_obstacle_depth_m"])
        score = (unreached, depth, check["violation_count"])
        if best is None or score < best[0]:
            best = (score, name, plan)
        if unreached == 0 and depth <= REPAIRABLE_DEPTH_M:
            break
    if best is None:
        raise refused
    return best[2], best[1]


def shorter_route_prior(
    spec: str, scenario: Scenario, horizon: int, seed: int, than: Prior, ratio: float, max_waypoints: int | None = None
):
    """The prior `spec` (a planner's whole plan, long horizon) when its plan ends at every goal, misses the
    exact check by at most REPAIRABLE_DEPTH_M and its longest robot path is at most `ratio` × that of
    `than`'s plan (any route, when `than` has no plan: the straight line in free space); else None. Also a record of the comparison (lands in the plan's info). The route, not
    the plan's own timing, is compared: the sampler keeps a plan prior's route but re-paces it
    (a-field-dense-8: orca's 9.7 m route times slower than prioritized-astar's 14.4 m one as planned, and
    faster once sampled and polished, docs/makespan.md, eighth session). A planner that refuses the scene
    gives None, and so does a plan longer than max_waypoints (its sampling cost grows with them: a plan
    that waits long has a short route and a long horizon, e.g. orca-bias on swap-24, 352 waypoints)."""
    from simplan.feasibility import check_plan

    try:
        other = make_prior(spec, scenario, horizon, seed=seed, long_horizon=True)
    except UserError as e:
        return None, {"spec": spec, "refused": str(e)}
    plan = other.plan
    check = check_plan(plan.positions, scenario, plan.dt)
    reached = bool((np.linalg.norm(plan.positions[:, -1] - scenario.goals, axis=-1) <= 0.1).all())
    depth = max(check["worst_robot_depth_m"], check["worst_obstacle_depth_m"])
    mine = longest_path_m(than.plan.positions) if than is not None and than.plan is not None else np.inf
    theirs = longest_path_m(plan.positions) if reached and depth <= REPAIRABLE_DEPTH_M else np.inf
    waypoints = other.trajectory.shape[1]
    record = {"spec": spec, "prior_longest_m": _finite(mine), "other_longest_m": _finite(theirs), "waypoints": waypoints}
    short = max_waypoints is None or waypoints <= max_waypoints
    return (other if short and np.isfinite(theirs) and theirs <= ratio * mine else None), record


def runner_up_priors(prior: Prior | None, scenario: Scenario, horizon: int, seed: int, count: int) -> list[Prior]:
    """Up to `count` priors from the other priority orders that prioritized-astar listed for `prior`'s plan
    (info["runners_up"]), each re-planned in that order with the same options: its first order (longest
    distance first, the prior before the order search) when that was not kept, then the next best. A door's
    queue changes with the order, and the best grid plan is not always the fastest once sampled and
    polished (docs/makespan.md, tenth session). Empty when the prior is not prioritized-astar's plan."""
    from simplan.registry import make_planner

    info = getattr(getattr(prior, "plan", None), "info", None) or {}
    if info.get("planner") != "prioritized-astar" or count < 1:
        return []
    out = []
    listed = info.get("runners_up", [])  # by rank; the first order's plan (the distance order) comes first here
    for runner in sorted(listed, key=lambda r: not r.get("first_order", False))[:count]:
        order = ",".join(map(str, runner["priority"]))
        planner = make_planner("prioritized-astar", **info["options"], order=runner["priority"])
        plan = planner.plan(scenario, seed=seed)
        out.append(plan_prior(plan, f"planner:prioritized-astar (order {order})", long_horizon(horizon, plan)))
    return out


def longest_path_m(positions: np.ndarray) -> float:
    """The longest robot path of positions (N, T, 2), metres."""
    return float(np.linalg.norm(np.diff(positions, axis=1), axis=-1).sum(1).max())


def _finite(x: float) -> float | None:
    return float(x) if np.isfinite(x) else None


_long = long_horizon


def make_prior(
    spec: str | None, scenario: Scenario, horizon: int, seed: int = 0, long_horizon: bool = False
) -> Prior | None:
    """Parse a `--prior` string into a Prior for this scenario (None for 'none').

    long_horizon: file and planner priors keep their own length (`long_horizon()`), not `horizon`."""
    if spec is None or spec == "none":
        return None
    kind, _, arg = spec.partition(":")
    n = scenario.n_robots
    if kind in ("uniform-sparse", "prefix-ratio"):
        try:
            value = int(arg) if kind == "uniform-sparse" else float(arg)
        except ValueError:
            raise UserError(f"prior {short(spec)}: expected {kind}:<number>") from None
        mask = (
            uniform_sparse_mask(horizon, value)
            if kind == "uniform-sparse"
            else prefix_ratio_mask(horizon, value)
        )
        traj = straight_line(scenario.starts, scenario.goals, horizon)
        return Prior(trajectory=traj, mask=np.broadcast_to(mask, (n, horizon)).copy(), spec=spec)
    if kind == "file":
        plan = load_plan(_split_k(arg, spec, horizon)[0], n_robots=n)
        horizon = _long(horizon, plan) if long_horizon else horizon
        return plan_prior(plan, spec, horizon, _split_k(arg, spec, horizon)[1])
    if kind == "planner":
        from simplan.registry import make_planner

        name = _split_k(arg, spec, horizon)[0]
        if name == "diffusion":
            raise UserError("prior planner:diffusion would call itself; name another planner")
        plan = make_planner(name).plan(scenario, seed=seed)
        horizon = _long(horizon, plan) if long_horizon else horizon
        return plan_prior(plan, spec, horizon, _split_k(arg, spec, horizon)[1])
    if kind == "first-feasible":
        if not arg or "diffusion" in arg.split("|"):
            raise UserError(f"prior {short(spec)}: expected first-feasible:NAME|NAME (not diffusion)")
        plan, used = first_feasible_plan(arg.split("|"), scenario, seed)
        return plan_prior(plan, f"{spec} (used {used})", _long(horizon, plan) if long_horizon else horizon)
    raise UserError(
        f"unknown prior {short(spec)} (choices: none, uniform-sparse:K, prefix-ratio:R, file:PATH, planner:NAME, "
        "first-feasible:NAME|NAME)"
    )


def plan_prior(plan, spec: str, horizon: int, mask: np.ndarray | None = None) -> Prior:
    """A whole plan as a prior of `horizon` waypoints (resampled in time); `mask` (horizon,): the waypoints
    it guides, every one by default."""
    mask = np.ones(horizon, bool) if mask is None else mask
    return Prior(
        trajectory=resample_in_time(plan.positions, horizon),
        mask=np.broadcast_to(mask, (plan.n_robots, horizon)).copy(),
        spec=spec,
        seconds=plan.seconds,
        plan=plan,
    )
