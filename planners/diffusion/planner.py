"""The `diffusion` planner: shipped (or given) U-Net weights + the guided sampler, N robots in one batch.

Presets bundle sampler settings:
  paper   the paper's constants exactly (300 DDIM steps, η = 0.0025, its cost weights)
  default the tuned setting `simplan run` uses (see docs/RESULTS.md for what changed and why)
  fast    fewest steps that still meet the swap targets on 2 CPU cores
Without --prior the planner picks Uniform-Sparse 30 of the straight line in free space (the paper's choice)
and, among obstacles, Uniform-Sparse 6 of the A* paths (the paper's "coarse planning procedure"; its own
choice, 6 waypoints of the straight line, warm-starts robots inside obstacles on random fields).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import torch

from planners.base import reject_options
from planners.diffusion.costs import CostConfig
from planners.diffusion.guided import SamplerConfig, guided_sample
from planners.diffusion.priors import Prior, make_prior
from planners.diffusion.process import DiffusionSchedule, ScheduleConfig
from planners.diffusion.weights import load_default, load_weights
from simplan.errors import UserError
from simplan.plan import Plan
from simplan.protocol import LoopHints
from simplan.scenario import Scenario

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
    return "planner:astar:6" if scenario.obstacles else "uniform-sparse:30"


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
        **options,
    ):
        reject_options(self.name, options)
        preset = preset or "default"
        if preset not in PRESETS:
            raise UserError(f"unknown preset '{preset}' (choices: {', '.join(PRESETS)})")
        config = PRESETS[preset]
        changes = {"record_steps": tuple(record_steps)}
        if steps is not None:
            changes["steps"] = int(steps)
            if config.start_level is not None:  # keep the warm start at the same noise level
                changes["start_level"] = round(config.start_level * int(steps) / config.steps)
        if method is not None:
            changes["method"] = method
        if pin_goal is not None:
            changes["pin_goal"] = bool(pin_goal)
        if cost is not None:
            changes["cost"] = cost
        self.config = replace(config, **changes)
        self.preset = preset
        self.prior_spec = prior
        self.device = torch.device(device)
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

    def _config_for(self, scenario: Scenario, has_prior: bool = True) -> SamplerConfig:
        config = self.config.with_costs(lambda c: replace(c, dt=self.dt, v_max=scenario.limits.v_max))
        if not has_prior:  # a warm start needs something to start from: begin at pure noise
            config = replace(config, start_level=None)
        if config.start_level is not None and config.start_level >= config.steps:
            raise UserError(f"--steps {config.steps}: the preset warm-starts at step {config.start_level}")
        return config

    def _sample(self, scenario: Scenario, prior: Prior | None, config: SamplerConfig, seed: int):
        generator = torch.Generator(device="cpu").manual_seed(int(seed))
        return guided_sample(
            self.model,
            self.schedule,
            scenario.starts,
            scenario.goals,
            scenario.obstacle_field,
            prior,
            config,
            generator,
            horizon=self.horizon,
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
        prior = make_prior(self.prior_spec or default_prior(scenario), one, self.horizon, seed=seed)
        config = self._config_for(one, prior is not None)
        result = self._sample(one, prior, config.with_costs(CostConfig.without_collision), seed)
        return result, prior

    def plan(self, scenario: Scenario, seed: int = 0, prior=None) -> Plan:
        """prior: an object with `trajectory` (N, T, 2) world metres and `mask` (N, T) bool (e.g. a
        closed loop's shifted remainder of its last plan); it overrides the --prior spec."""
        if prior is not None:
            prior = _as_prior(prior, scenario.n_robots, self.horizon)
        else:
            spec = self.prior_spec or default_prior(scenario)
            prior = make_prior(spec, scenario, self.horizon, seed=seed)
        config = self._config_for(scenario, prior is not None)
        result = self._sample(scenario, prior, config, seed)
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
            "sampling_wall_seconds": result.wall_seconds,
            "network_seconds": result.network_seconds,
            "final_cost": {k: float(v[-1]) for k, v in result.cost_history.items()},
            "weights": {k: self.meta.get(k) for k in ("steps_trained", "final_loss", "dataset_sha256")},
        }
        arrays = {f"cost_{k}": v for k, v in result.cost_history.items()}
        for i, snap in result.snapshots.items():
            arrays[f"x0_step{i}"] = snap
        return Plan(positions=result.positions, dt=self.dt, info=info, arrays=arrays)


def _as_prior(prior, n: int, horizon: int) -> Prior:
    traj = np.asarray(prior.trajectory, float)
    mask = np.asarray(prior.mask, bool)
    if traj.shape != (n, horizon, 2) or mask.shape != (n, horizon):
        raise UserError(
            f"prior: expected trajectory ({n}, {horizon}, 2) and mask ({n}, {horizon}), "
            f"got {traj.shape} and {mask.shape}"
        )
    return Prior(trajectory=traj, mask=mask, spec=str(getattr(prior, "spec", "programmatic")))
