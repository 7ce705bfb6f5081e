"""The `diffusion` planner: shipped (or given) U-Net weights + the guided sampler, N robots in one batch.

Presets bundle sampler settings:
  paper   the paper's constants exactly (300 DDIM steps, η = 0.0025, its cost weights)
  default the tuned setting `simplan run` uses (see docs/RESULTS.md for what changed and why)
  fast    fewest steps that still meet the swap targets on 2 CPU cores
Without --prior the planner picks Uniform-Sparse 30 of the straight line in free space (the paper's choice)
and, among obstacles, a whole space-time plan (`default_prior`: prioritized-astar's, else orca-bias's),
followed waypoint by waypoint over as many waypoints as the task needs (docs/maps.md; Uniform-Sparse 6 of
per-robot A* paths, the earlier choice, cut walls' corners and lost the waiting order on real maps).
Geometry comes from the scenario's robot_radius (simplan.feasibility.MARGINS). Among obstacles (and in
free space when the time polish runs) it samples B joint candidates in one network batch, refines them together and returns the best that passes the exact
plan check (simplan.feasibility), reporting how many passed. A feasible plan is then re-solved on a shorter
clock (time_polish.py; on for `default`, `polish=0|1` switches it) and kept when it times faster; teams of
more than `polish_robots=N` robots (default POLISH_ROBOTS) are handed on unpolished. With the polish and no
--prior, candidates are also drawn around a second prior, another planner's whole plan
(orca-bias's in free space; orca's among obstacles when its route is ≥ 10 % shorter), and the fastest
team-timed candidate of both draws is polished (docs/makespan.md, eighth session).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import torch

from planners.base import bool_option, number_option, reject_options
from planners.diffusion.choose import Choice, choose, violation_summary
from planners.diffusion.costs import CostConfig
from planners.diffusion.guided import SamplerConfig, guided_sample
from planners.diffusion.priors import (
    REPAIRABLE_DEPTH_M,
    Prior,
    make_prior,
    runner_up_priors,
    shorter_route_prior,
)
from planners.diffusion.process import DiffusionSchedule, ScheduleConfig
from planners.diffusion.refine import refine
from planners.diffusion.time_polish import PolishConfig, polish_plan, team_makespan_s
from planners.diffusion.weights import load_default, load_weights
from simplan.errors import UserError
from simplan.feasibility import MARGINS, clearance, separation
from simplan.limits import short
from simplan.plan import Plan
from simplan.protocol import LoopHints
from simplan.scenario import Scenario
from simplan.timing import proven_makespan_s

# Why `default` departs from the paper (numbers in docs/RESULTS.md):
# - vel 0.2 → 0.005: with η = 0.0025 in the 10 m data frame, the velocity term's step × curvature is ~40 on
#   zig-zag modes, so each guidance step amplifies waypoint jitter instead of removing it; 0.005 makes it
#   ~1. Speed limits are enforced downstream anyway (ruckig timing stretches the plan).
# - smooth 0.002 → 0.05, col 0.25 → 1.5, sdf 0.1 → 1.0: still stable steps (≤ 1.5), strong enough to act
#   within 50 steps instead of 300; d_robot 1.0 → 1.1 m so the hinge's resting point clears 1.0 m.
# - warm start: begin at DDIM step 20 of 50 (diffusion index ≈ 590) from the noised prior, skipping the
#   high-noise steps where a CPU-trained model's x̂0 is least reliable; halves the network calls.
# - pin_goal: the last waypoint is the goal (inpainting, as Diffuser conditions on goals).
# - refine: instead of the paper's nothing (and our earlier 300 plain polish steps), 100 L-BFGS iterations of
#   the same cost plus path energy (refine.py) on the final sample: keeps the sampled mode, removes the
#   model's detours and jitter, and shortens Table I paths (docs/NOTES.md). The collision hinge weighs 20
#   against the energy's 1.0 so that shortening never pulls two centres under 1.0 m.
_TUNED_COST = CostConfig(vel=0.005, sdf=1.0, col=1.5, smooth=0.05, d_robot=1.1)
_REFINE_COST = replace(_TUNED_COST, col=20.0, energy=1.0)
_TUNED = SamplerConfig(
    steps=50,
    start_level=20,
    pin_goal=True,
    max_guidance_m=0.2,
    cost=_TUNED_COST,
    refine_iters=100,
    refine_cost=_REFINE_COST,
)
PRESETS: dict[str, SamplerConfig] = {
    "paper": SamplerConfig(steps=300),
    "default": _TUNED,
    # 25 DDIM steps, warm start at 20: 5 network calls from diffusion index ≈ 200 (docs/warm_start.md)
    "fast": replace(_TUNED, steps=25, start_level=20, refine_iters=60),
}


def default_prior(scenario: Scenario) -> str:
    """Free space: Uniform-Sparse 30 of the straight line (the paper). Among obstacles: a whole space-time
    plan, so the sample inherits its route and waiting order — prioritized-astar's within its own CPU time
    limit (with a per-robot expansion cap, else once more without it in one priority order), else
    orca-bias's when that one passes the exact check or is close enough to repair
    (priors.first_feasible_plan). prioritized-astar first at every team size: on e-blocks-100 it gave a
    plan 3× shorter in time than orca-bias's, so the whole diffusion plan took 32.7 s of CPU instead of
    93.1 s (docs/maps.md)."""
    if not scenario.obstacles:
        return "uniform-sparse:30"
    astar = (f"prioritized-astar@max_expansions={PRIOR_EXPANSIONS}+order_budget={PRIOR_ORDER_NODES}"
             f"+time_limit={PRIOR_ASTAR_SECONDS}")
    # When the capped prior fails (a robot that waits long in traffic on a big map needs more: every
    # restart left one unrouted), prioritized-astar is asked once more without the cap, in its first
    # priority order only, before orca-bias's plan (3-6x slower in time there): 32 robots on 40 x 40-cell
    # rooms maps and e-blocks-100 (docs/maps.md, fifteenth session). Where the capped prior passes,
    # nothing changes.
    uncapped = f"prioritized-astar@orders=1+time_limit={PRIOR_ASTAR_SECONDS}"
    return f"first-feasible:{astar}|{uncapped}|orca-bias"


def default_candidates(scenario: Scenario, polish: bool = False) -> int:
    """Joint candidates per plan (docs/maps.md measured 1, 2, 4): in free space one, or POLISH_CANDIDATES
    when the time polish runs (Table I is met by one; the polish's makespan gains most from the choice,
    docs/makespan.md, seventh session); DEFAULT_CANDIDATES among obstacles; the batch within
    MAX_BATCH_ROBOTS rows (sampling and refine cost grow with B·N·T)."""
    if scenario.obstacles:
        wanted = DEFAULT_CANDIDATES
    elif polish:
        wanted = POLISH_CANDIDATES
    else:
        return 1
    return max(1, min(wanted, MAX_BATCH_ROBOTS // scenario.n_robots))


DEFAULT_CANDIDATES = 2
# in free space with the time polish (docs/makespan.md, seventh session): the sampled passing sides set how
# far the polish can lower the clock (swap-10: 1.15-1.26 x the bound over the candidates of one seed), and
# the unpolished team timing ranks them well for 15 ms each
POLISH_CANDIDATES = 4
MAX_BATCH_ROBOTS = 64  # B·N rows per batch at most (B ≥ 1): a crowd of 36 or more samples one candidate
# With the polish and the planner's own prior: candidates are also drawn around this planner's plan (free
# space: always; among obstacles: when its longest path is at most OTHER_ROUTE x the default prior's, 3 of
# the 41 map files up to 16 robots, none of the suite's obstacle scenarios) if it has at most
# OTHER_WAYPOINTS x the first draw's waypoints; priors.shorter_route_prior, docs/makespan.md, eighth session
# teams of up to this many robots are polished by default (`polish_robots=`; docs/maps.md, ninth session)
POLISH_ROBOTS = 100
OTHER_PRIOR_FREE = "planner:orca-bias"
OTHER_PRIOR_OBSTACLES = "planner:orca"
OTHER_ROUTE = 0.9
OTHER_WAYPOINTS = 2  # x the first draw's waypoints at most (the second draw's cost grows with them)
ORDER_DRAWS = 4  # draws around prioritized-astar's plan, its first (distance) order and its next-best orders
PRIOR_FLOOR = 0.5  # w_t ≥ this for plan priors (_follow_plan_prior)
PLAN_PRIOR_START = 0.8  # warm start at this fraction of the DDIM steps for plan priors
SWEEP = 2  # points between waypoints that the refine's hinges also hold clear among obstacles
# CPU s for the prioritized-astar prior (its own time limit): a slow prior cannot eat the plan's budget
PRIOR_ASTAR_SECONDS = 20
PRIOR_EXPANSIONS = 20_000  # per robot, for the prioritized-astar prior (bounds its cost on big teams)
# The prior's extra priority orders stop at this many search nodes (prioritized-astar's order_budget):
# about 11 CPU s here, well inside PRIOR_ASTAR_SECONDS, so the prior depends on the seed only where the
# default 4 M (about 21 s here) could meet that clock on a slower machine. At the prior's settings the
# map benchmark's heaviest files spent at most 1.27 M (docs/maps.md, eleventh session).
PRIOR_ORDER_NODES = 2_000_000
PAIR_LIST_FROM = 24  # robots: from here the collision term sums only blocks of robots that meet
HARD_WEIGHT = 1e4  # the refine's stiff hinges at the check's distances + HARD_SLACK_M (costs.CostConfig)
HARD_SLACK_M = 0.03
PAIR_WINDOW = 16  # time steps per block of that neighbour list (costs.active_blocks)


class DiffusionPlanner:
    name = "diffusion"
    # In the closed loop (simplan.loop), measured with the shipped weights:
    # - plans are timed on a 4x faster clock: a fresh 60-waypoint plan is slow, ruckig never speeds a plan
    #   up, and without it the loop closes in on its goals only geometrically;
    # - robots captured near their goals are 0.1 m discs to the others, not full-size: the cost keeps
    #   1.0 m of clearance from obstacle surfaces, so a 0.3 m disc would demand 1.3 m between centres,
    #   more than neighbouring goals are apart on swap-32's circle (1.26 m), and the last robots never
    #   settled (19/32 and 4/32 at their goals after 60 s); at 0.1 m the keep-out is 1.1 m, the planner's
    #   own robot–robot distance, and swap-32 finishes.
    loop_hints = LoopHints(uses_prior=True, timing_speedup=4.0, captured_radius=0.1)

    def __init__(
        self,
        prior: str | None = None,
        steps: int | None = None,
        preset: str | None = None,
        weights: str | None = None,
        device: str = "cpu",
        method: str | None = None,
        pin_goal: bool | None = None,
        record_steps: tuple[int, ...] = (),
        cost: CostConfig | None = None,
        candidates=None,
        polish=None,
        keep_clearance=None,
        polish_robots=None,
        **options,
    ):
        reject_options(self.name, options)
        preset = preset or "default"
        if preset not in PRESETS:
            raise UserError(f"unknown preset {short(preset)} (choices: {', '.join(PRESETS)})")
        config = PRESETS[preset]
        changes = {"record_steps": tuple(record_steps)}
        steps = number_option(self.name, "steps", steps, None, 1, integer=True)  # ≤ the schedule's K: below
        if steps is not None:
            changes["steps"] = steps
            if config.start_level is not None:  # keep the warm start at the same noise level
                changes["start_level"] = round(config.start_level * steps / config.steps)
        if method is not None:
            if method not in ("ddim", "ddpm"):
                raise UserError(f"planner '{self.name}': option 'method' must be ddim or ddpm, got {short(method)}")
            changes["method"] = method
        if pin_goal is not None:
            changes["pin_goal"] = bool_option(self.name, "pin_goal", pin_goal, True)
        if cost is not None:
            if not isinstance(cost, CostConfig):
                raise UserError(f"planner '{self.name}': option 'cost' must be a CostConfig (Python only)")
            changes["cost"] = cost
        self.config = replace(config, **changes)
        self.preset = preset
        self.prior_spec = prior
        self.candidates = number_option(self.name, "candidates", candidates, None, 1, 64, integer=True)
        # the time polish (time_polish.py): on by default for `default` only (0.4-0.8 CPU s on swap-10 would
        # triple `fast`'s 0.25 s; `paper` is the paper's method)
        self.polish = bool(number_option(self.name, "polish", polish, int(preset == "default"), 0, 1, integer=True))
        # keep_clearance=1: the polish keeps the unpolished plan's minimum distance (~1.07 m on the swaps);
        # off by default, measured: worst executed makespan / bound 1.34-1.42 on swap-6/8/10 with it,
        # 1.20-1.25 without (robots then pass 0.65-0.8 m apart, the exact check asks 0.65)
        # polish_robots=N: teams of up to N robots are polished (and drawn around the second prior); larger
        # ones are handed on unpolished (the polish's CPU time and memory grow with the team, docs/maps.md)
        self.polish_config = PolishConfig(
            keep_clearance=bool(number_option(self.name, "keep_clearance", keep_clearance, 0, 0, 1, integer=True)),
            max_robots=number_option(self.name, "polish_robots", polish_robots, POLISH_ROBOTS, 1, integer=True),
        )
        try:
            self.device = torch.device(device)
        except (RuntimeError, TypeError, ValueError):
            raise UserError(f"planner '{self.name}': option 'device' must be a torch device (cpu, cuda, cuda:0), got {short(device)}") from None
        self.model, self.meta = load_weights(weights, self.device) if weights else load_default(self.device)
        self.model.eval()
        self.schedule = DiffusionSchedule(
            ScheduleConfig.from_dict(self.meta.get("schedule", {})), self.device
        )
        self.horizon = int(self.meta.get("horizon", 60))
        self.dt = float(self.meta.get("dt", 0.1))
        self.config = replace(self.config, scale=float(self.meta.get("scale_m", 10.0)))
        if self.config.method == "ddim" and not 1 <= self.config.steps <= self.schedule.K:
            raise UserError(f"--steps {self.config.steps}: must be in 1..{self.schedule.K}")

    def _config_for(
        self, scenario: Scenario, has_prior: bool = True, dt: float | None = None
    ) -> SamplerConfig:
        """The preset with the scenario's geometry: hinges rest at 2r + cost_robot between robots and
        r + cost_obstacle from obstacles (1.1 m and 1.0 m at r = 0.3, the tuned values); among obstacles
        the refine also holds the points between waypoints clear (swept terms)."""
        r = scenario.robot_radius
        d_robot, d_safe = separation(r, MARGINS.cost_robot), clearance(r, MARGINS.cost_obstacle)
        config = self.config.with_costs(
            lambda c: replace(
                c, dt=dt or self.dt, v_max=scenario.limits.v_max, d_robot=d_robot, d_safe=d_safe
            )
        )
        if config.refine_cost is not None:
            config = replace(
                config,
                refine_cost=replace(
                    config.refine_cost,
                    sweep=SWEEP if scenario.obstacles else 0,
                    hard=HARD_WEIGHT,
                    hard_robot=separation(r, MARGINS.check + HARD_SLACK_M),
                    hard_obstacle=clearance(r, MARGINS.check + HARD_SLACK_M),
                ),
            )
        if scenario.n_robots >= PAIR_LIST_FROM:  # exact neighbour blocks instead of N² × T pair terms
            config = config.with_costs(lambda c: replace(c, pair_window=PAIR_WINDOW))
        if not has_prior:  # a warm start needs something to start from: begin at pure noise
            config = replace(config, start_level=None)
        if config.start_level is not None and config.start_level >= config.steps:
            raise UserError(f"--steps {config.steps}: the preset warm-starts at step {config.start_level}")
        return config

    def _sample(
        self, scenario: Scenario, prior: Prior | None, config: SamplerConfig, seed: int, candidates: int = 1
    ):
        generator = torch.Generator(device="cpu").manual_seed(int(seed))
        horizon = prior.trajectory.shape[1] if prior is not None else self.horizon
        return guided_sample(
            self.model,
            self.schedule,
            scenario.starts,
            scenario.goals,
            scenario.obstacle_field,
            prior,
            config,
            generator,
            horizon=horizon,
            candidates=candidates,
        )

    def sample_single_agent(self, scenario: Scenario, samples: int, robot: int = 0, seed: int = 0):
        """Single-agent multimodality (paper Sec. V-B): `samples` copies of one robot's task in one batch,
        collision term off, so they are candidate solutions, not robots. Returns (SampleResult, Prior)."""
        one = replace(
            scenario,
            name=f"{scenario.name}-robot{robot}x{samples}",
            starts=scenario.starts[[robot] * samples],
            goals=scenario.goals[[robot] * samples],
        )
        # the copies overlap, so a space-time prior cannot be planned for them: the coarse A* paths
        spec = self.prior_spec or ("planner:astar:6" if scenario.obstacles else "uniform-sparse:30")
        prior = make_prior(spec, one, self.horizon, seed=seed)
        config = self._config_for(one, prior is not None)
        result = self._sample(one, prior, config.with_costs(CostConfig.without_collision), seed)
        return result, prior

    def plan(self, scenario: Scenario, seed: int = 0, prior=None) -> Plan:
        """prior: an object with `trajectory` (N, T, 2) world metres and `mask` (N, T) bool (e.g. a
        closed loop's shifted remainder of its last plan); it overrides the --prior spec."""
        given_prior = prior is not None
        if given_prior:
            prior = _as_prior(prior, scenario.n_robots)
        else:
            spec = self.prior_spec or default_prior(scenario)
            prior = make_prior(spec, scenario, self.horizon, seed=seed, long_horizon=True)
        polishing = self.polish and not given_prior
        b = self.candidates or default_candidates(scenario, polishing)
        draws = [self._draw(scenario, prior, seed, b, polishing)]
        other, other_record = None, None
        # A second prior, another planner's whole plan, when the planner picks its prior and polishes: in free
        # space orca-bias's (its one-sided passing is a roundabout; the straight line's candidates pick their
        # passing sides by chance: swap-10 1.08-1.16 x the bound executed, with orca-bias's plan 0.99), among
        # obstacles orca's when its route is much shorter (a-field-dense-8: 9.7 m against prioritized-astar's
        # 14.4 m). Candidates are drawn around both, and the polish's ranking (team timing) picks among all.
        if polishing and self.prior_spec is None and scenario.n_robots <= self.polish_config.max_robots:
            spec = OTHER_PRIOR_OBSTACLES if scenario.obstacles else OTHER_PRIOR_FREE
            cap = OTHER_WAYPOINTS * draws[0].teams.shape[2]
            other, other_record = shorter_route_prior(spec, scenario, self.horizon, seed, prior, OTHER_ROUTE, cap)
            if other is not None:
                draws.append(self._draw(scenario, other, seed, b, polishing))
        other_draw = draws[-1] if other is not None else None
        # Among obstacles the priority order of the prior's plan sets who waits at a door (b-door-2.0-6-r06:
        # 1.42-2.33 x the bound over 30 orders): candidates are also drawn around prioritized-astar's
        # next-best orders, and every draw's pick is polished (docs/makespan.md, tenth session).
        if polishing and self.prior_spec is None and scenario.obstacles:
            for alternative in runner_up_priors(prior, scenario, self.horizon, seed, ORDER_DRAWS - 1):
                draws.append(self._draw(scenario, alternative, seed, b, polishing))
        ranked = min(range(len(draws)), key=lambda k: (not draws[k].choice.feasible, draws[k].makespan_s))
        # Polished: among obstacles every feasible draw; in free space (and past the polish's team gate) the
        # one the team timing ranks first. Not for a closed loop's replans (a given prior): those are timed
        # on the loop's own faster clock.
        polished = {}
        if polishing:
            every = scenario.obstacles and scenario.n_robots <= self.polish_config.max_robots
            for k in range(len(draws)) if every else [ranked]:
                d = draws[k]
                if d.choice.feasible:
                    polished[k] = polish_plan(Plan(d.choice.positions, d.choice.dt), scenario, self.polish_config, d.makespan_s)
        # several polished draws: the one the executor's default (robots) timing finishes first; the
        # polish's own figure is the fixed team clock, which ranks near-ties the other way (0.1-0.7 %)
        timed = {k: proven_makespan_s(polished[k][0], scenario.limits, timing="robots") for k in polished} if len(polished) > 1 else {}
        pick = min(polished, key=lambda k: (timed.get(k, 0.0), k)) if polished else ranked
        draw = draws[pick]
        prior, config, result, choice = draw.prior, draw.config, draw.result, draw.choice
        chosen, plan_positions, plan_dt, checks = choice.label, choice.positions, choice.dt, choice.checks
        info = {
            "planner": self.name,
            "seed": seed,
            "preset": self.preset,
            "prior": prior.describe() if prior else {"spec": "none"},
            "prior_chosen_by_default": self.prior_spec is None,
            "steps": config.steps if config.method == "ddim" else self.schedule.K,
            "sampler": {k: v for k, v in config.to_dict().items() if k != "record_steps"},
            "method": config.method,
            "pin_goal": config.pin_goal,
            "sampling_wall_seconds": sum(d.result.wall_seconds for d in draws),
            "network_seconds": sum(d.result.network_seconds for d in draws),
            "final_cost": {k: float(v[-1]) for k, v in result.cost_history.items()},
            "horizon": int(draw.teams.shape[2]),
            "candidates": b,
            "candidates_feasible": int(sum(c["feasible"] for c in checks["refined"])),
            # checked only when no refined candidate passed (None: not checked)
            "raw_candidates_feasible": None
            if "raw" not in checks
            else int(sum(c["feasible"] for c in checks["raw"])),
            "candidate_violations": {
                kind: [violation_summary(c) for c in cs] for kind, cs in checks.items()
            },
            "chosen_candidate": chosen,
            "cost_geometry": {"d_robot_m": config.cost.d_robot, "d_safe_m": config.cost.d_safe},
            "weights": {k: self.meta.get(k) for k in ("steps_trained", "final_loss", "dataset_sha256")},
        }
        if other_record is not None:
            info["other_prior"] = dict(other_record, sampled=other is not None, chosen=draw is other_draw)
            if other is not None:
                info["other_prior"]["makespans_s"] = [draws[0].makespan_s, other_draw.makespan_s]
        arrays = {f"cost_{k}": v for k, v in result.cost_history.items()}
        for i, snap in result.snapshots.items():
            arrays[f"x0_step{i}"] = snap
        if len(draws) > 1:
            info["draws"] = [
                {"prior": d.prior.spec if d.prior else "none", "feasible": bool(d.choice.feasible), "makespan_s": d.makespan_s,
                 "polished_makespan_s": _polished_makespan(polished[k][1], d.makespan_s) if k in polished else None,
                 "timed_makespan_s": timed.get(k)}
                for k, d in enumerate(draws)
            ]
        if pick in polished:
            done, info["time_polish"] = polished[pick]
            plan_positions, plan_dt = done.positions, done.dt
        return Plan(positions=plan_positions, dt=plan_dt, info=info, arrays=arrays)

    def _draw(self, scenario: Scenario, prior: Prior | None, seed: int, b: int, polishing: bool) -> Draw:
        """B joint candidates sampled around `prior` and the one choose() picks among them; an anchored
        prior (a closed loop's remainder on a map, Prior.anchored) is kept to (REPLAN_ANCHOR, _clear_route)."""
        dt = prior.seconds / (prior.trajectory.shape[1] - 1) if prior is not None and prior.seconds else self.dt
        config = self._config_for(scenario, prior is not None, dt)
        if prior is not None and prior.anchored:
            if config.refine_iters > 0:
                config = replace(config, refine_anchor=REPLAN_ANCHOR)
            if _clear_route(prior, scenario):  # held as a planner's plan is: the sample keeps its route
                config = _follow_plan_prior(config)
        if prior is not None and prior.spec.startswith(("planner:", "file:", "first-feasible:")):
            config = _follow_plan_prior(config)
        result = self._sample(scenario, prior, config, seed, b)
        teams = result.positions.reshape(b, scenario.n_robots, *result.positions.shape[1:])
        raws = None if result.raw_positions is None else result.raw_positions.reshape(teams.shape)

        def repair(team):  # one more refine from where the first stopped (L-BFGS restarts fresh)
            cost = config.refine_cost or config.cost
            anchor = (prior.trajectory, prior.mask, config.refine_anchor) if config.refine_anchor > 0 else None
            return refine(team, scenario.goals, scenario.obstacle_field, cost, config.refine_iters, config.pin_goal,
                          anchor=anchor)  # fmt: skip

        # what the polish is for (the shortest timing) picks among the candidates that pass, when it runs
        rank = (lambda team: team_makespan_s(Plan(team, dt), scenario.limits)) if polishing else None
        choice = choose(teams, raws, prior, scenario, dt, repair if config.refine_iters > 0 else None, rank)
        makespan = 0.0  # the pick's team-timed makespan (what the polish minimises) when it runs
        if polishing:
            timed = choice.rank is not None
            makespan = choice.rank if timed else team_makespan_s(Plan(choice.positions, choice.dt), scenario.limits)
        return Draw(prior, config, result, teams, choice, makespan)


@dataclass(frozen=True)
class Draw:
    """One prior's sampled candidates (planner._draw) and choose()'s pick among them."""

    prior: Prior | None
    config: SamplerConfig
    result: object  # guided.SampleResult
    teams: np.ndarray  # (B, N, T, 2)
    choice: Choice
    makespan_s: float  # the pick's team-timed makespan when the polish runs, else 0


def _polished_makespan(record: dict, unpolished_s: float) -> float:
    """The team-timed makespan polish_plan's record reports for the plan it returned."""
    return record["makespan_after_s"] if record.get("accepted") else unpolished_s


# × Σ mask ‖x − prior‖² in a replan's refine (Prior.anchored: a closed loop's remainder of its last plan on a map):
# without it the obstacle comfort hinge pulled a replan's first waypoints back from a nearby obstacle
# before the path passed it, and each replan a second later did the same (a-field-medium-8, robot 1
# failed: robot 5 crept 3 m from its goal for 80 s; docs/closed_loop_maps.md, sixteenth session). Weight 1
# (the path energy's): there weights 1, 10 and 100 gave the same first waypoints to the centimetre.
REPLAN_ANCHOR = 1.0


def _clear_route(prior: Prior, scenario: Scenario) -> bool:
    """Whether an anchored prior (a closed loop's remainder on a map) is a route to keep as a planner's
    plan is kept (_follow_plan_prior): its waypoints and segment midpoints keep every robot's disc out of
    the obstacles but for what the refine repairs (REPAIRABLE_DEPTH_M). One that runs into an obstacle
    that appeared or a robot that failed is not: the sample must leave it."""
    traj = prior.trajectory
    points = np.concatenate([traj, 0.5 * (traj[:, 1:] + traj[:, :-1])], axis=1).reshape(-1, 2)
    depth = scenario.robot_radius - scenario.obstacle_field.sdf(points)
    return float(depth.max(initial=-np.inf)) <= REPAIRABLE_DEPTH_M


def _follow_plan_prior(config: SamplerConfig) -> SamplerConfig:
    """A whole plan as the prior (a space-time plan among obstacles): held at weight ≥ PRIOR_FLOOR to the
    clean end and warm-started late (80 % of the steps), so the sample keeps the plan's homotopy and
    waiting order. Measured on doorway and rooms maps (docs/maps.md): with the paper's w_t alone every
    candidate cut a wall's corner, with the floor every candidate passed the exact check."""
    start = max(config.start_level or 0, round(PLAN_PRIOR_START * config.steps))
    return replace(config, prior_floor=PRIOR_FLOOR, start_level=min(start, config.steps - 1))


# A given prior's waypoints (a closed loop's remainder of its last plan keeps that plan's length, which on a
# map is long_horizon's, not the model's): a multiple of the U-Net's two halvings, at most this many
# (the longest prior the planner makes itself, the warehouse's 16 agents, has 800).
PRIOR_WAYPOINTS_MAX = 4096


def _as_prior(prior, n: int) -> Prior:
    traj = np.asarray(prior.trajectory, float)
    mask = np.asarray(prior.mask, bool)
    if traj.ndim != 3 or traj.shape[0] != n or traj.shape[2] != 2 or mask.shape != traj.shape[:2]:
        raise UserError(
            f"prior: expected trajectory ({n}, T, 2) and mask ({n}, T), got {traj.shape} and {mask.shape}"
        )
    horizon = traj.shape[1]
    if horizon % 4 or not 4 <= horizon <= PRIOR_WAYPOINTS_MAX:
        raise UserError(f"prior: {horizon} waypoints; a prior has a multiple of 4, 4..{PRIOR_WAYPOINTS_MAX}")
    if not np.isfinite(traj).all():
        raise UserError("prior: the trajectory has NaN or infinite values")
    return Prior(trajectory=traj, mask=mask, spec=str(getattr(prior, "spec", "programmatic")),
                 anchored=getattr(prior, "anchored", False) is True)  # fmt: skip
