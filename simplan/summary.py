"""What `simplan run` and `simplan execute` print: a few lines read off report.json, never the other way."""

from __future__ import annotations

from pathlib import Path


def print_run_summary(report: dict, out_dir: Path) -> None:
    """The verdict, plan, timing and execution of an open-loop run in a few terminal lines."""
    ex, pl, tm = report["execution"], report["plan"], report["timing"]
    verdict = "SUCCESS" if report["success"] else "FAILED"
    reached = sum(ex["reached"])
    md = pl["min_robot_distance_m"]
    print(
        f"{report['scenario']} · {report['planner']} · seed {report['seed']}: {verdict} — "
        f"{ex['robot_robot_contacts']} robot–robot and {ex['robot_obstacle_contacts']} robot–obstacle "
        f"contacts, goals reached {reached}/{len(ex['reached'])}"
    )
    wall = pl.get("wall_seconds")
    print(
        f"  plan {pl['seconds']:.1f} s, length mean {pl['length_m']['mean']:.2f} m"
        + (f", min distance {md:.3f} m" if md is not None else "")
        + (f", planned in {wall:.2f} s" if wall is not None else "")
        + f" · timed {tm['makespan_s']:.1f} s ({tm['method']}, {tm['makespan_over_lower_bound'] or 0:.2f}× the "
        f"{tm['lower_bound_s']:.1f} s bound{'' if tm['proof']['ok'] else ', PROOF FAILED'})"
        + (f" · executed min distance {emd:.3f} m" if (emd := ex["min_robot_distance_m"]) is not None else "")
    )
    print_physics(ex)
    print_safety(ex)
    if "grid_departure" in ex:
        from simplan.formats.departure import summary_line

        print("  " + summary_line(ex["grid_departure"], report["plan"].get("planner_info", {})))
    print(f"  wrote {out_dir / 'report.json'}" + (f" and {report['video']}" if report["video"] else ""))


def print_physics(ex: dict) -> None:
    """One line when physics went unstable (the run then failed)."""
    ph = ex["physics"]
    if not ph["stable"]:
        print(f"  PHYSICS UNSTABLE at {ph['unstable_at_s']:.2f} s ({ph['message']}); the run counts as failed")


def print_safety(ex: dict) -> None:
    """One line of safety-filter interventions, when the filter ran."""
    sf = ex.get("safety_filter")
    if sf:
        busy = [i for i, k in enumerate(sf["interventions"]) if k]
        print(
            f"  safety filter: {sf['total_interventions']} interventions (control steps × robots)"
            + (f", robots {busy}" if busy else "")
        )


def print_closed_loop_summary(report: dict, out_dir: Path) -> None:
    """The verdict, replans and execution of a closed-loop run in a few terminal lines."""
    ex, cl = report["execution"], report["closed_loop"]
    print(
        f"{report['scenario']} · {report['planner']} · seed {report['seed']} · closed loop: "
        f"{'SUCCESS' if report['success'] else 'FAILED'} — {ex['robot_robot_contacts']} robot–robot and "
        f"{ex['robot_obstacle_contacts']} robot–obstacle contacts, working robots at goal "
        f"{cl['working_robots_reached']}/{cl['working_robots']} after {ex['sim_seconds']:.1f} s ({cl['ended']})"
    )
    w = cl["replan_wall_seconds"]
    refused = len(cl.get("rejected_infeasible", ()))
    print(
        f"  {cl['replans']} replans"
        + (f", {w['mean']:.2f} s mean / {w['max']:.2f} s max wall" if w["mean"] is not None else "")
        + f", {cl['mode_changes']} mode changes"
        + (f", {refused} refused (failed the plan check)" if refused else "")
        + (f", {cl['fresh_plans']} planned afresh (the last plan blocked)" if cl.get("fresh_plans") else "")
    )
    print_physics(ex)
    print_safety(ex)
    print(f"  wrote {out_dir / 'report.json'}" + (f" and {report['video']}" if report["video"] else ""))
