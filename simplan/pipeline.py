"""run = plan → time → execute → report (simplan.outcome). Each stage takes the previous stage's value;
none reaches back."""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from simplan import limits
from simplan.errors import UserError
from simplan.feasibility import check_starts
from simplan.outputs import publish_dir
from simplan.plan import Plan, check_bounds, coordinate_bound, json_default, path_lengths, save_plan
from simplan.registry import make_planner
from simplan.scenario import Scenario

REPORT_NAME = "report.json"
PLAN_NAME = "plan.npz"


def make_plan(scenario: Scenario, planner, seed: int = 0, **options) -> tuple[Plan, float]:
    """Plan with a registered planner (a name, with options) or a planner object; returns the plan and
    the planning wall time in seconds."""
    check_starts(scenario)  # no plan can be feasible from overlapping starts: bad input, exit 2
    p = make_planner(planner, **options) if isinstance(planner, str) else planner
    t0 = time.perf_counter()
    plan = p.plan(scenario, seed=seed)
    wall = time.perf_counter() - t0
    if not isinstance(plan, Plan):
        raise UserError(f"planner '{planner}' returned {type(plan).__name__}, not a simplan Plan")
    if plan.n_robots != scenario.n_robots:
        raise UserError(f"planner '{planner}' returned {plan.n_robots} robots for {scenario.n_robots}")
    return check_bounds(plan, coordinate_bound(scenario)), wall  # (a user's planner: a plan file's bounds)


def execute_plan(
    scenario: Scenario,
    plan: Plan,
    *,
    video: Path | None = None,
    goal_tolerance: float = 0.1,
    progress: bool = False,
    safety_filter: bool = False,
    timing: str = "robots",
) -> dict:
    """Time the plan with ruckig, execute it in MuJoCo; returns the timing and execution sections.

    timing: "robots" (each robot at its own pace, coupled where the plan has robots meet; falls back to
    release/team when unproven or slower), "release" (the team clock until a robot's last interaction),
    "groups" or "team" (one phase for everyone); see simplan.timing.
    The timing section carries the makespan, per-robot finish times, the lower bound and the proof.

    safety_filter: run the CBF safety filter (controllers/safety.py) between controller and actuators;
    the execution section then has a `safety_filter` entry (config, interventions per robot).
    """
    reference, execution = time_and_execute(
        scenario, plan, video=video, goal_tolerance=goal_tolerance, progress=progress, safety_filter=safety_filter,
        timing=timing,
    )
    return stages(reference, execution, scenario, plan)


def time_and_execute(
    scenario: Scenario,
    plan: Plan,
    *,
    video=None,
    goal_tolerance: float = 0.1,
    progress: bool = False,
    safety_filter: bool = False,
    timing: str = "robots",
):
    """`execute_plan`'s typed values: (Reference, Execution)."""
    from controllers.safety import SafetyFilter
    from simplan.render import recording
    from simplan.sim import execute  # imported late: MUJOCO_GL must be chosen before mujoco loads
    from simplan.timing import time_plan

    _check_duration(plan.n_robots, float(path_lengths(plan.positions).max()) / scenario.limits.v_max, "at least")
    reference = time_plan(plan, scenario.limits, timing=timing)
    _check_duration(plan.n_robots, reference.duration_s, "")
    safety = SafetyFilter() if safety_filter else None
    with recording(video) as on_frame:
        execution = execute(
            scenario,
            reference,
            goal_tolerance=goal_tolerance,
            on_frame=on_frame,
            progress=progress,
            safety=safety,
        )
    return reference, execution


def stages(reference, execution, scenario: Scenario | None = None, plan: Plan | None = None) -> dict:
    """report.json's `timing` and `execution` sections of a reference and its execution; with the
    scenario and plan of a grid solution, also how far physics departs from the grid's timing."""
    section = execution.to_dict()
    cells = plan.arrays.get("grid_cells") if plan is not None else None
    if cells is not None and scenario is not None and scenario.grid is not None:
        from simplan.formats.departure import grid_departure

        section["grid_departure"] = grid_departure(
            execution.times, execution.positions, np.asarray(cells), scenario.grid, plan.dt
        )
    return {"timing": reference.to_dict(), "execution": section}


def _check_duration(n_robots: int, seconds: float, qualifier: str, control_dt: float = 0.01) -> None:
    """Refuse, before simulating, an execution longer than limits.SIM_SECONDS_MAX or recording more
    than limits.SIM_SAMPLES_MAX robot-steps (its position and reference history)."""
    samples = n_robots * seconds / control_dt
    if seconds > limits.SIM_SECONDS_MAX or samples > limits.SIM_SAMPLES_MAX:
        raise UserError(
            f"the timed plan lasts {qualifier + ' ' if qualifier else ''}{seconds:.0f} s for {n_robots} robots; "
            f"at most {limits.SIM_SECONDS_MAX:.0f} s and {limits.SIM_SAMPLES_MAX:.0e} robot-steps (check limits.v_max)"
        )


def write_outputs(out_dir: Path, report: dict, plan: Plan, extra: Callable[[Path], None] | None = None) -> Path:
    """plan.npz and report.json (and whatever `extra(folder)` writes: the picture, the page), placed
    atomically (simplan.outputs.publish_dir); returns the folder they are in: `out_dir`, or a fresh
    sibling if `out_dir` gained files while the run worked."""

    def write(folder: Path) -> None:
        save_plan(plan, folder / PLAN_NAME)
        (folder / REPORT_NAME).write_text(json.dumps(report, indent=2, default=json_default) + "\n")
        if extra is not None:
            extra(folder)

    return publish_dir(Path(out_dir), write)

