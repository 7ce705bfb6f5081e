"""Time polish (issue #15): reshape a feasible plan so that it is dynamically feasible on a SHORTER clock.

A refined diffusion plan keeps its sampled pacing (plan speeds 0.4–1.9 m/s on one 5.9 s clock) and
kinks where a hinge holds a robot; the timing then slows the whole team to whatever its fastest or
sharpest robot allows (1.5–1.6 × the makespan bound on swap-8/10, docs/makespan.md). Here the plan is
re-solved on a FIXED plan clock T = c × (lower bound): the waypoints of the time-dilated plan are
optimised (L-BFGS, float64, start and goal fixed) against hinges on the finite-difference speed,
acceleration and jerk in the 2D norm, the refine's robot–robot and robot–obstacle hinges (comfort and
the stiff ones at the exact check's distances) and the path energy. c is lowered in steps, each solve
warm-started from the last (a cold solve at a small c settles in a local minimum with robots in
contact), and the smallest c whose plan passes the exact check AND whose team-timed makespan beats the
unpolished plan's is kept; otherwise the plan is handed on unchanged. What was tried is recorded.

Why the limits are ½ a_max and ½ j_max on the plan clock, and the ends are NOT rest to rest (measured,
docs/makespan.md): the team timing bounds each 2D norm by the triangle inequality and cruises at rate 1
only while |p''| ≤ ½ a_max and |p'''| ≤ ½ j_max; it always ramps its own phase up from rest and down to
rest, so a plan that already starts and stops at rest is timed ~0.1 × the bound slower than one that
does not, and a plan at the full limits is stretched by √2.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass

import numpy as np
import torch

from planners.diffusion.costs import collision_costs, energy_cost, sdf_costs
from planners.diffusion.refine import _energy_cholesky
from simplan.feasibility import MARGINS, check_plan, clearance, separation
from simplan.plan import Plan
from simplan.timing import time_plan
from simplan.timing.proof import lower_bound_s, swept_min_distance


@dataclass(frozen=True)
class PolishConfig:
    speed: float = 1.0  # × v_max: the plan-clock speed the hinge allows (the timing proves the rest)
    accel: float = 0.5  # × a_max: ½ for the team timing's triangle inequality
    jerk: float = 0.5  # × j_max
    start: float = 1.25  # first clock tried, × the lower bound (capped below the unpolished makespan)
    # when the first clock fails (a cold solve settles in a local minimum, or a map's detours need more
    # time than the straight-line bound says), tried once more halfway to the unpolished makespan
    step: float = 0.05  # the clock is lowered by this × the bound per stage
    floor: float = 1.05  # never below this × the bound
    iters: int = 60  # L-BFGS iterations per stage
    max_stages: int = 5  # solves per plan at most (bounded, deterministic CPU time)
    dynamics_weight: float = 1e4  # on the normalised speed / acceleration / jerk hinges
    hard_weight: float = 1e4  # on the hinges at the check's distances + HARD_SLACK_M
    comfort_weight: float = 20.0  # on the comfort hinges (the refine's 2r + cost margin), vs energy 1
    max_robots: int = 24  # larger teams are handed on unpolished (bounded CPU time)
    # the stiff robot–robot hinge rests at the unpolished plan's own minimum distance (− KEEP_SLACK_M, at
    # most the comfort distance) instead of the check's: the polish may not buy time with clearance
    keep_clearance: bool = False  # measured: True times 0.04–0.09 × the bound slower on swap-6/8/10

    def to_dict(self) -> dict:
        return asdict(self)


HARD_SLACK_M = 0.03  # the stiff hinges rest this far beyond the check's distances (as in the refine)
KEEP_SLACK_M = 0.02


def _norm(v: torch.Tensor) -> torch.Tensor:
    return torch.sqrt((v * v).sum(-1) + 1e-12)


def dynamics_excess(x: torch.Tensor, dt: float, caps) -> tuple[torch.Tensor, list[float]]:
    """Σ max(0, ‖D^k x‖ / cap_k − 1)² over the first three finite differences D^k x / dt^k of
    x (N, T, 2), and the largest ‖D^k x‖ / cap_k of each (for the record)."""
    total, worst = x.new_zeros(()), []
    d = x
    for cap in caps:
        d = (d[:, 1:] - d[:, :-1]) / dt
        ratio = _norm(d) / cap
        total = total + (torch.relu(ratio - 1.0) ** 2).sum()
        worst.append(float(ratio.detach().max()) if ratio.numel() else 0.0)
    return total, worst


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

    def cost(self, x: torch.Tensor, dt: float) -> torch.Tensor:
        c = self.config
        col = collision_costs(x[None], self.robot_d)
        value = energy_cost(x) + c.comfort_weight * col[0] + c.hard_weight * col[1]
        if len(self.field):
            sdf = sdf_costs(x, self.field, self.obstacle_d)
            value = value + c.comfort_weight * sdf[0] + c.hard_weight * sdf[1]
        return value + c.dynamics_weight * dynamics_excess(x, dt, self.caps)[0]

    def __call__(self, x_init: np.ndarray, dt: float) -> tuple[np.ndarray, list[float]]:
        """L-BFGS from x_init (N, M, 2) on clock dt, ends fixed; the solution and its worst ratios."""
        x = torch.as_tensor(x_init, dtype=torch.float64)
        m = x.shape[1]
        base = x[:, 1:-1].contiguous()
        chol = _energy_cholesky(m - 2, True)  # the refine's change of variables: energy isotropic in z
        z = torch.zeros_like(base, requires_grad=True)

        def full(zz):
            return torch.cat([x[:, :1], base + torch.linalg.solve_triangular(chol, zz, upper=True), x[:, -1:]], 1)

        opt = torch.optim.LBFGS(
            [z], lr=1.0, max_iter=self.config.iters, history_size=20, line_search_fn="strong_wolfe",
            tolerance_grad=1e-9, tolerance_change=1e-12,
        )

        def closure():
            opt.zero_grad()
            value = self.cost(full(z), dt)
            value.backward()
            return value

        with torch.enable_grad():
            opt.step(closure)
        with torch.no_grad():
            out = full(z)
            worst = dynamics_excess(out, dt, self.caps)[1]
        return out.numpy(), worst


def polish_plan(plan: Plan, scenario, config: PolishConfig | None = None) -> tuple[Plan, dict]:
    """The polished plan if it passes the exact check and its team-timed makespan beats `plan`'s, else
    `plan` itself; and the record of what was tried (lands in the plan's info under `time_polish`)."""
    config = config or PolishConfig()
    cpu0 = time.process_time()
    lim = scenario.limits
    info: dict = {"config": config.to_dict(), "tried": [], "accepted": False}
    if plan.n_robots > config.max_robots or plan.n_robots < 1 or plan.horizon < 4:
        info["reason"] = f"skipped: {plan.n_robots} robots (polish only up to {config.max_robots})"
        return plan, info
    bound = lower_bound_s(scenario.starts, scenario.goals, lim.v_max, lim.a_max, lim.j_max)
    before = _team_makespan(plan, lim)
    info.update(lower_bound_s=bound, makespan_before_s=before if np.isfinite(before) else None)
    if not np.isfinite(before) or bound <= 0:
        info["reason"] = "skipped: the unpolished plan has no proven team timing"
        return plan, info
    solve = _Solve(scenario, config, swept_min_distance(plan.positions))
    c = min(config.start, before / bound - config.step)
    retry = 0.5 * (c + before / bound)
    x, best, cold = plan.positions, None, True
    while c >= config.floor - 1e-9 and len(info["tried"]) < config.max_stages:
        dt = c * bound / (plan.horizon - 1)
        x, worst = solve(plan.positions if cold else x, dt)  # the plan on the new clock, or the last stage
        feasible = bool(check_plan(x, scenario, dt)["feasible"])
        makespan = _team_makespan(Plan(x, dt), lim) if feasible else None
        info["tried"].append(
            {"clock_over_bound": round(c, 4), "feasible": feasible, "makespan_s": makespan,
             "worst_ratios": [round(w, 3) for w in worst]}
        )
        if feasible and makespan < (best[2] if best else before):
            best = (x.copy(), dt, makespan, c)
        if feasible:
            c, cold = c - config.step, False
        elif len(info["tried"]) == 1 and retry - c >= config.step:
            c = retry  # a cold solve this low settled in a local minimum: start higher
        else:
            break  # lower clocks only get harder from here
    info["cpu_s"] = time.process_time() - cpu0
    if best is None:
        info["reason"] = "no polished plan passed the check with a shorter team timing"
        return plan, info
    x, dt, makespan, c = best
    info.update(accepted=True, clock_over_bound=round(c, 4), makespan_after_s=makespan, reason="shorter team timing")
    return Plan(positions=x, dt=dt, info=plan.info, arrays=plan.arrays), info


def _team_makespan(plan: Plan, limits) -> float:
    ref = time_plan(plan, limits, timing="team")
    return float(ref.finish_times().max()) if ref.info["proof"]["ok"] else float("inf")
