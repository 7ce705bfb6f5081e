"""Time polish (issue #15): reshape a feasible plan so that it is dynamically feasible on a SHORTER clock.

A refined diffusion plan keeps its sampled pacing (plan speeds 0.4–1.9 m/s on one 5.9 s clock) and
kinks where a hinge holds a robot; the timing then slows the whole team to whatever its fastest or
sharpest robot allows (1.5–1.6 × the makespan bound on swap-8/10, docs/makespan.md). Here the plan is
re-solved on a FIXED plan clock T = c × (lower bound): the waypoints of the time-dilated plan are
optimised (L-BFGS, float64, start and goal fixed) against hinges on the finite-difference speed,
acceleration and jerk in the 2D norm, the refine's robot–robot and robot–obstacle hinges (comfort and
the stiff ones at the exact check's distances) and the path energy. c starts at 1.25 and is lowered in
steps of 0.05 down to 0.9, then bisected between the lowest feasible and the highest failed clock, each
solve warm-started from the lowest feasible one (a cold solve at a small c settles in a local minimum with
robots in contact); at most 8 solves (6 among obstacles, where the prior already costs seconds; 10 for crowds
among obstacles, which need them and whose pair term sums only the robots that meet). The plan
with the shortest team-timed makespan that passes the exact check is kept if it beats the unpolished
plan's; otherwise the plan is handed on unchanged. What was tried is recorded.
Cost and gradient in numpy (the refine's terms, planners.diffusion.costs, checked against them in
tests/test_time_polish.py) and scipy's L-BFGS-B: on these small problems autograd and torch's L-BFGS
were most of the time (swap-10: 1.4 → 0.5 CPU s per plan, same plans to the reported digits).

Why the limits are ½ a_max and ½ j_max on the plan clock, and the ends are NOT rest to rest (measured,
docs/makespan.md): the team timing bounds each 2D norm by the triangle inequality and cruises at rate 1
only while |p''| ≤ ½ a_max and |p'''| ≤ ½ j_max; it always ramps its own phase up from rest and down to
rest, so a plan that already starts and stops at rest is timed ~0.1 × the bound slower than one that
does not, and a plan at the full limits is stretched by √2. Retargeting the polish at the planned timing
(simplan/timing/planned.py: rest-to-rest ends, near-full limits, the plan's own clock) was measured worse
on swap-8/10 (docs/makespan.md, fourth session): most of those ~0.1 × the bound are the ramps, which the
bound contains too.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass
from functools import lru_cache

import numpy as np
import torch
from scipy.optimize import minimize

from planners.diffusion.refine import energy_cholesky
from simplan.feasibility import MARGINS, check_plan, clearance, separation
from simplan.plan import Plan
from simplan.timing import proven_makespan_s
from simplan.timing.proof import lower_bound_s, swept_min_distance
from simplan.timing.team import SEGMENTS


@dataclass(frozen=True)
class PolishConfig:
    speed: float = 1.0  # × v_max: the plan-clock speed the hinge allows (the timing proves the rest)
    accel: float = 0.5  # × a_max: ½ for the team timing's triangle inequality
    jerk: float = 0.5  # × j_max
    start: float = 1.25  # first clock tried, × the lower bound (capped below the unpolished makespan)
    # when the first clock fails (a cold solve settles in a local minimum, or a map's detours need more
    # time than the straight-line bound says), tried once more halfway to the unpolished makespan
    step: float = 0.05  # the clock is lowered by this × the bound per stage
    floor: float = 0.9  # never below this × the bound (free ends: a plan clock may be under the bound)
    # in free space a failed cold solve is continued once too before the clock is raised (swap-6/8: 1.39 ->
    # 1.33 / 1.28 x the bound where 1.25 failed cold); among obstacles a map's detours make 1.25 simply too
    # short (a-field-dense-8, b-door-2.0-6-r06 fail it continued too), so the stage goes to the retry
    continue_cold: bool = True
    resolution: float = 0.02  # the bisection stops once the failed and the feasible clock are this close
    iters: int = 60  # L-BFGS iterations per stage
    max_stages: int = 8  # solves per plan at most (bounded, deterministic CPU time)
    max_stages_obstacles: int = 6  # among obstacles (measured: c-rooms-2x2-8 1.56 → 1.45 with 6)
    dynamics_weight: float = 1e4  # on the normalised speed / acceleration / jerk hinges
    hard_weight: float = 1e4  # on the hinges at the check's distances + HARD_SLACK_M
    comfort_weight: float = 20.0  # on the comfort hinges (the refine's 2r + cost margin), vs energy 1
    max_robots: int = 24  # larger teams are handed on unpolished (bounded CPU time)
    # crowds, teams of more than crowd_above robots: the robot–robot hinges are summed only over the (pair,
    # block of pair_window steps) whose bounding boxes come within reach (pair_hinges_blocks: the same
    # value and gradient for a fraction of the dense grid's N²·T), and among obstacles the clock search
    # gets max_stages_crowds solves (its first cold solve fails and the bisection starts from halfway to
    # the unpolished makespan: e-blocks-64 1.61 -> 1.49 x the bound with 10, docs/maps.md, ninth session).
    # Teams up to crowd_above keep the dense sum and the stage budgets above (Table I, bitwise).
    crowd_above: int = 24
    pair_window: int = 16
    max_stages_crowds: int = 10
    # the stiff robot–robot hinge rests at the unpolished plan's own minimum distance (− KEEP_SLACK_M, at
    # most the comfort distance) instead of the check's: the polish may not buy time with clearance
    keep_clearance: bool = False  # the plan may pass as close as the exact check allows (see planner.py)

    def to_dict(self) -> dict:
        return asdict(self)


HARD_SLACK_M = 0.03  # the stiff hinges rest this far beyond the check's distances (as in the refine)
KEEP_SLACK_M = 0.02
KEEP_ACCEPT_M = 0.05  # a polished plan keeps the unpolished minimum distance to within this
AGAIN_ITERS = 3  # × iters for the one continued solve after a failed stage


def dynamics_excess(x: np.ndarray, dt: float, caps) -> tuple[float, np.ndarray, list[float]]:
    """Σ max(0, ‖D^k x‖ / cap_k − 1)² over the first three finite differences D^k x = Δ^k x / dt^k of
    x (N, T, 2): its value, its gradient (N, T, 2), and the largest ‖D^k x‖ / cap_k of each."""
    value, worst, grads = 0.0, [], []
    d = x
    for cap in caps:
        d = np.diff(d, axis=1) / dt
        norm = np.sqrt((d * d).sum(-1) + 1e-12)
        over = np.maximum(norm / cap - 1.0, 0.0)
        value += float((over * over).sum())
        worst.append(float(norm.max() / cap) if norm.size else 0.0)
        grads.append((2.0 * over / (cap * norm))[..., None] * d)
    grad = np.zeros_like(x)
    for k in range(len(caps), 0, -1):  # back through Δ^k: the adjoint of a forward difference, k times
        g = grads[k - 1]
        for _ in range(k):
            up = np.zeros((g.shape[0], g.shape[1] + 1, 2))
            up[:, 1:] += g
            up[:, :-1] -= g
            g = up / dt
        grad += g
    return value, grad, worst


def pair_hinges(x: np.ndarray, distances, weights) -> tuple[float, np.ndarray]:
    """Σ_t Σ_{i<j} Σ_k w_k max(0, d_k − ‖x_t^i − x_t^j‖)² (costs.collision_costs at each distance, weighted)
    and its gradient; x (N, T, 2). Dense in N²·T: for teams up to crowd_above robots (pair_hinges_blocks above)."""
    diff = x[:, None] - x[None]  # (N, N, T, 2)
    dist = np.sqrt((diff * diff).sum(-1) + 1e-12)
    off = ~np.eye(len(x), dtype=bool)[..., None]
    value, slope = _hinges(dist, off, distances, weights, 0.5)  # every pair counted twice in the (N, N) grid
    return value, ((slope / dist)[..., None] * diff).sum(1)


def _hinges(dist: np.ndarray, keep: np.ndarray, distances, weights, scale: float) -> tuple[float, np.ndarray]:
    """(scale · Σ_k w_k Σ max(0, d_k − dist)² over the `keep` entries, its slope d/d dist per entry)."""
    value, slope = 0.0, np.zeros_like(dist)
    for d, w in zip(distances, weights):
        short = np.where(keep, np.maximum(d - dist, 0.0), 0.0)
        value += scale * w * float((short * short).sum())
        slope -= 2.0 * w * short
    return value, slope


def pair_hinges_blocks(x: np.ndarray, distances, weights, window: int) -> tuple[float, np.ndarray]:
    """pair_hinges summed only where it can be nonzero: time is cut into blocks of `window` steps and a
    (pair, block) counts only when the two robots' bounding boxes in that block are closer than the largest
    distance on both axes (costs.active_blocks, the refine's rule; elsewhere every hinge and its gradient
    are exactly 0).
    Found anew at every evaluation, so nothing is assumed about how far the solve moves the robots."""
    n, t = x.shape[:2]
    blocks = -(-t // window)
    pad = blocks * window - t
    xp = np.concatenate([x, np.repeat(x[:, -1:], pad, axis=1)], 1) if pad else x
    xw = xp.reshape(n, blocks, window, 2)
    # costs.active_blocks' rule in numpy (calling that torch function here: 1.6x slower per evaluation at
    # 100 robots, and this runs at every L-BFGS step)
    lo, hi = xw.min(2), xw.max(2)  # (N, W, 2)
    i, j = np.triu_indices(n, 1)
    gap = np.maximum(lo[i] - hi[j], lo[j] - hi[i])  # (P, W, 2)
    p, w = np.nonzero((gap < max(distances)).all(-1))
    grad = np.zeros_like(xw)
    if not len(p):
        return 0.0, grad.reshape(n, -1, 2)[:, :t]
    a, b = i[p], j[p]
    diff = xw[a, w] - xw[b, w]  # (K, window, 2)
    dist = np.sqrt((diff * diff).sum(-1) + 1e-12)
    real = (w[:, None] * window + np.arange(window)) < t  # the padding repeats the last step: once
    value, slope = _hinges(dist, real, distances, weights, 1.0)
    g = (slope / dist)[..., None] * diff
    np.add.at(grad, (a, w), g)
    np.add.at(grad, (b, w), -g)
    return value, grad.reshape(n, -1, 2)[:, :t]


def obstacle_hinges(x: np.ndarray, field, distances, weights) -> tuple[float, np.ndarray]:
    """Σ Σ_k w_k max(0, d_k − D(x))² with D the field's signed distance (costs.sdf_costs) and its gradient."""
    sdf, normal = field.nearest(x.reshape(-1, 2), below=max(distances))  # (the hinges are 0 from there)
    value, slope = 0.0, np.zeros_like(sdf)
    for dd, w in zip(distances, weights):
        short = np.maximum(dd - sdf, 0.0)
        value += w * float((short * short).sum())
        slope -= 2.0 * w * short
    return value, (slope[:, None] * normal).reshape(x.shape)


class _Solve:
    """One plan's polish problem: the hinges fixed by the scenario, the clock given per solve."""

    def __init__(self, scenario, config: PolishConfig, plan_min: float = 0.0):
        r, lim = scenario.robot_radius, scenario.limits
        self.config = config
        self.field = scenario.obstacle_field
        self.caps = (config.speed * lim.v_max, config.accel * lim.a_max, config.jerk * lim.j_max)
        comfort, hard = separation(r, MARGINS.cost_robot), separation(r, MARGINS.check + HARD_SLACK_M)
        if config.keep_clearance:
            hard = max(hard, min(plan_min, comfort) - KEEP_SLACK_M)
        self.robot_d = (comfort, hard)
        self.obstacle_d = (clearance(r, MARGINS.cost_obstacle), clearance(r, MARGINS.check + HARD_SLACK_M))

    def pairs(self, x: np.ndarray, weights) -> tuple[float, np.ndarray]:
        """The robot–robot hinges: dense up to crowd_above robots, else over the blocks that meet."""
        if len(x) <= self.config.crowd_above:
            return pair_hinges(x, self.robot_d, weights)
        return pair_hinges_blocks(x, self.robot_d, weights, self.config.pair_window)

    def value_and_grad(self, x: np.ndarray, dt: float) -> tuple[float, np.ndarray]:
        """The polish cost of x (N, T, 2) on clock dt and its gradient (numpy: ~5× cheaper than autograd
        on these small problems, where every torch op's overhead dominates)."""
        c = self.config
        step = np.diff(x, axis=1)
        value = float((step * step).sum())  # path energy (costs.energy_cost)
        grad = np.zeros_like(x)
        grad[:, :-1] -= 2.0 * step
        grad[:, 1:] += 2.0 * step
        weights = (c.comfort_weight, c.hard_weight)
        terms = [self.pairs(x, weights)] if len(x) > 1 else []
        if len(self.field) and len(x) > 1:  # among obstacles also at segment midpoints (the refine's sweep)
            v, g_mid = self.pairs(0.5 * (x[:, 1:] + x[:, :-1]), weights)
            g = np.zeros_like(x)
            g[:, 1:] += 0.5 * g_mid
            g[:, :-1] += 0.5 * g_mid
            terms.append((v, g))
        if len(self.field):
            terms.append(obstacle_hinges(x, self.field, self.obstacle_d, weights))
        dyn, dyn_grad, _ = dynamics_excess(x, dt, self.caps)
        terms.append((c.dynamics_weight * dyn, c.dynamics_weight * dyn_grad))
        for v, g in terms:
            value += v
            grad += g
        return value, grad

    def __call__(self, x_init: np.ndarray, dt: float, iters: int) -> tuple[np.ndarray, list[float]]:
        """L-BFGS from x_init (N, M, 2) on clock dt, ends fixed; the solution and its worst ratios."""
        x = np.asarray(x_init, float)
        m = x.shape[1]
        # the refine's change of variables x_free = base + R⁻¹ z (RᵀR the path energy's Hessian): the
        # energy is isotropic in z, so L-BFGS need not learn the path Laplacian's spread of curvatures
        r_inv = _energy_inverse(m - 2)
        base = x[:, 1:-1]

        def full(zz: np.ndarray) -> np.ndarray:
            return np.concatenate([x[:, :1], base + np.matmul(r_inv, zz), x[:, -1:]], 1)

        def value_and_grad(zf: np.ndarray):
            value, grad = self.value_and_grad(full(zf.reshape(base.shape)), dt)
            return value, np.matmul(r_inv.T, grad[:, 1:-1]).ravel()

        options = {"maxiter": int(iters), "maxcor": 20, "gtol": 1e-9, "ftol": 1e-15}
        res = minimize(value_and_grad, np.zeros(base.size), jac=True, method="L-BFGS-B", options=options)
        out = full(res.x.reshape(base.shape))
        return out, dynamics_excess(out, dt, self.caps)[2]


def polish_plan(
    plan: Plan, scenario, config: PolishConfig | None = None, makespan_before_s: float | None = None
) -> tuple[Plan, dict]:
    """The polished plan if it passes the exact check and its team-timed makespan beats `plan`'s, else
    `plan` itself; and the record of what was tried (lands in the plan's info under `time_polish`).
    makespan_before_s: `plan`'s team_makespan_s when the caller has it already (the planner's ranking)."""
    config = config or PolishConfig()
    cpu0 = time.process_time()
    lim = scenario.limits
    info: dict = {"config": config.to_dict(), "tried": [], "accepted": False}
    if plan.n_robots > config.max_robots or plan.n_robots < 1 or plan.horizon < 4:
        info["reason"] = f"skipped: {plan.n_robots} robots (polish only up to {config.max_robots})"
        return plan, info
    bound = lower_bound_s(scenario.starts, scenario.goals, lim.v_max, lim.a_max, lim.j_max)
    before = team_makespan_s(plan, lim) if makespan_before_s is None else makespan_before_s
    info.update(lower_bound_s=bound, makespan_before_s=before if np.isfinite(before) else None)
    if not np.isfinite(before) or bound <= 0:
        info["reason"] = "skipped: the unpolished plan has no proven team timing"
        return plan, info
    plan_min = swept_min_distance(plan.positions)
    solve = _Solve(scenario, config, plan_min)
    # keep_clearance: the hinge alone does not hold it (it trades against the dynamics hinges: swap-8
    # 1.08 -> 0.78 m measured), so a polished plan must also show it to count
    keep = min(plan_min, solve.robot_d[0]) - KEEP_ACCEPT_M if config.keep_clearance else 0.0
    c = min(config.start, before / bound - config.step)
    retry = 0.5 * (c + before / bound)
    # Search over the clock: from the first feasible one down in steps, then bisecting between the lowest
    # feasible and the highest failed clock down to `resolution`; each solve warm-starts from the lowest
    # feasible clock's plan (the unpolished plan until one is found), and a failed warm solve is continued
    # once before the clock counts as failed.
    best, x, x_hi, hi, lo, again, retried = None, plan.positions, plan.positions, None, None, False, False
    stages = config.max_stages_obstacles if len(scenario.obstacles) else config.max_stages
    if len(scenario.obstacles) and plan.n_robots > config.crowd_above:
        stages = config.max_stages_crowds
    while c >= config.floor - 1e-9 and len(info["tried"]) < stages:
        dt = c * bound / (plan.horizon - 1)
        x, worst = solve(x if again else x_hi, dt, config.iters * (AGAIN_ITERS if again else 1))
        feasible = bool(check_plan(x, scenario, dt)["feasible"]) and (not config.keep_clearance or swept_min_distance(x) >= keep)
        makespan = team_makespan_s(Plan(x, dt), lim) if feasible else None
        info["tried"].append(
            {"clock_over_bound": round(c, 4), "feasible": feasible, "makespan_s": makespan,
             "worst_ratios": [round(w, 3) for w in worst]}
        )
        if feasible:
            hi, x_hi, again = c, x, False
            if makespan < (best[2] if best else before):
                best = (x.copy(), dt, makespan, c)
        elif not again and (hi is not None or (config.continue_cold and not len(scenario.obstacles))):
            again = True  # measured: a solve that stops a few mm inside a hinge passes when continued
            continue
        else:
            lo, again = c, False
            if hi is None:  # a cold solve this low settled in a local minimum: start higher, once
                if retried or retry - c < config.step:
                    break
                c, retried = retry, True
                continue
        if lo is None:
            c = hi - config.step
        elif hi is None or hi - lo <= config.resolution + 1e-9:
            break
        else:
            c = 0.5 * (lo + hi)
    info["cpu_s"] = time.process_time() - cpu0
    if best is None:
        info["reason"] = "no polished plan passed the check with a shorter team timing"
        return plan, info
    x, dt, makespan, c = best
    info.update(accepted=True, clock_over_bound=round(c, 4), makespan_after_s=makespan, reason="shorter team timing")
    return Plan(positions=x, dt=dt, info=plan.info, arrays=plan.arrays), info


def team_makespan_s(plan: Plan, limits) -> float:
    """The plan's team-timed makespan, inf when that timing is not proven (what the polish minimises)."""
    return proven_makespan_s(plan, limits, timing="team", segments=SEGMENTS)  # the clock the polish was measured with


@lru_cache(maxsize=8)
def _energy_inverse(m: int) -> np.ndarray:
    """R⁻¹ of the refine's energy Cholesky factor (m free waypoints, goal pinned): the same for every
    solve of a plan (up to 6 per plan), so built once per horizon. Read-only."""
    r_inv = torch.linalg.inv(energy_cholesky(m, True)).numpy()
    r_inv.flags.writeable = False
    return r_inv
