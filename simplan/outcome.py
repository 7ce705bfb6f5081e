"""What a run came to: the one success rule and the one report.json builder, for open and closed loop.

`success` reads only the report's own sections, so whoever adds a condition (say, a plan check) adds it
here, and every command, bench and script that reports a verdict follows.
"""

from __future__ import annotations

from simplan.feasibility import check_plan
from simplan.plan import Plan, plan_metrics
from simplan.scenario import Scenario


def stopped_robots(execution: dict) -> list[int]:
    """Robots a `stop` event took out of the run (they failed; their goals no longer count)."""
    events = execution.get("events", ())
    return sorted({e["robot"] for e in events if e["type"] == "stop" and e.get("applied", True)})


def success(report: dict) -> bool:
    """An executed plan that passed its exact check (simplan.feasibility; a closed loop only ever follows
    plans that pass), stable physics, no contact of either kind, and every working (not stopped) robot
    within the goal tolerance at the end of the run."""
    if report.get("mode") != "closed-loop" and not report.get("plan", {}).get("feasible", True):
        return False
    ex = report["execution"]
    stopped = set(stopped_robots(ex))
    contacts = ex["robot_robot_contacts"] + ex["robot_obstacle_contacts"]
    working_reached = all(r for i, r in enumerate(ex["reached"]) if i not in stopped)
    return ex["physics"]["stable"] and contacts == 0 and working_reached


def build_report(
    scenario: Scenario,
    planner: str,
    seed: int | None,
    *,
    execution: dict,
    plan: Plan | None = None,
    plan_scenario: Scenario | None = None,
    plan_wall_s: float | None = None,
    timing: dict | None = None,
    video=None,
    closed_loop: dict | None = None,
    replans: list[dict] | None = None,
    check: dict | None = None,
) -> dict:
    """report.json. `plan` (made for `plan_scenario`, default the scenario) gives the plan and timing
    sections: the plan that was executed, or a closed loop's first plan. `closed_loop` and `replans` are
    a closed loop's summary and per-replan records. `pipeline.execute_plan`'s stages fit as
    `**stages` (timing, execution). `check`: the plan's exact check if already made (else made here)."""
    report = {
        "scenario": scenario.name,
        "planner": planner,
        "seed": seed,
        "robots": scenario.n_robots,
        "success": None,  # set below, from the finished report
    }
    if closed_loop is not None:
        report["mode"] = "closed-loop"
        report["closed_loop"] = closed_loop
        report["replans"] = replans if replans is not None else []
    if plan is not None:
        metrics = plan_metrics(plan, plan_scenario or scenario)
        metrics.update(check or check_plan(plan.positions, plan_scenario or scenario, plan.dt))
        metrics["wall_seconds"] = plan_wall_s
        if plan.info:
            metrics["planner_info"] = plan.info
        report["plan"] = metrics
        report["timing"] = timing
    report["execution"] = execution
    report["video"] = str(video) if video else None
    report["scenario_spec"] = scenario.to_dict()
    report["success"] = bool(success(report))
    return report
