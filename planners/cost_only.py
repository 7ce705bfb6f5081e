"""`cost-only`: the diffusion planner's planning cost minimised directly, with no diffusion model.

Same cost (the paper's weights, `CostConfig()` with v_max from the scenario), same horizon (T = 60,
Δt = 0.1 s) and same starting point as the diffusion planner's prior (the straight line start→goal cut
into T waypoints); the start waypoint stays fixed and every other waypoint is optimised by gradient
descent (Adam, learning rate decayed to zero so it settles instead of oscillating). What it lacks is the
learned prior over trajectories, so comparing it with `diffusion` shows what the model adds.

Symmetry: on a symmetric swap the straight lines meet head-on and the collision gradient of every pair
points exactly along its line, so the sideways gradient is exactly zero and plain descent would never
leave the line. A tiny seeded perturbation (Gaussian, `jitter` = 1 mm by default, on the interior
waypoints) breaks the tie; it makes the plan depend on the seed, deterministically.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import torch

from planners.base import number_option, reject_options
from planners.diffusion.costs import TERMS, CostConfig, PlanningCost
from simplan.plan import Plan
from simplan.prior import straight_line
from simplan.scenario import Scenario

HORIZON = 60
PAPER_RADIUS = 0.3  # m, the robots the paper's d_robot = d_safe = 1 m were chosen for
DT = 0.1


class CostOnlyPlanner:
    name = "cost-only"

    def __init__(self, iters=None, lr=None, jitter=None, cost: CostConfig | None = None, **options):
        reject_options(self.name, options)
        self.iters = number_option(self.name, "iters", iters, 1000, 1, 1_000_000, integer=True)
        self.lr = number_option(self.name, "lr", lr, 0.02, 1e-6, 10.0)
        self.jitter = number_option(self.name, "jitter", jitter, 1e-3, 0.0, 1.0)
        self.cost_config = cost or CostConfig()

    def plan(self, scenario: Scenario, seed: int = 0, prior=None) -> Plan:
        c = self.cost_config
        # the paper's distances are for 0.3 m robots: other radii shift them by the size difference
        grow = scenario.robot_radius - PAPER_RADIUS
        config = replace(
            c, dt=DT, v_max=scenario.limits.v_max, d_robot=c.d_robot + 2 * grow, d_safe=c.d_safe + grow
        )
        goals = torch.as_tensor(scenario.goals, dtype=torch.float64)
        cost = PlanningCost(config, goals, scenario.obstacle_field)

        init = straight_line(scenario.starts, scenario.goals, HORIZON)  # (N, T, 2)
        rng = np.random.default_rng(seed)
        init[:, 1:-1] += self.jitter * rng.standard_normal(init[:, 1:-1].shape)
        start = torch.as_tensor(init[:, :1], dtype=torch.float64)
        free = torch.nn.Parameter(torch.as_tensor(init[:, 1:], dtype=torch.float64))

        opt = torch.optim.Adam([free], lr=self.lr)
        # linear decay to zero: Adam's steps are ~lr in size, so a constant lr never settles
        sched = torch.optim.lr_scheduler.LambdaLR(opt, lambda k: 1.0 - k / self.iters)
        history = []
        for _ in range(self.iters):
            opt.zero_grad()
            total = cost(torch.cat([start, free], dim=1))
            total.backward()
            opt.step()
            sched.step()
            history.append(total.item())

        with torch.no_grad():
            x = torch.cat([start, free], dim=1)
            terms = cost.terms(x)
            final = {k: float(terms[k]) for k in TERMS}
            final["total"] = float(cost.total(terms))
        info = {
            "planner": self.name,
            "seed": seed,
            "iters": self.iters,
            "lr": self.lr,
            "jitter_m": self.jitter,
            "horizon": HORIZON,
            "cost_weights": config.to_dict(),
            "initial_cost": history[0],
            "final_cost": final,
        }
        return Plan(
            positions=x.numpy().copy(),
            dt=DT,
            info=info,
            arrays={"cost_total": np.asarray(history)},
        )
