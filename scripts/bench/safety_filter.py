"""Cost and effect of the CBF safety filter (controllers/safety.py), measured side by side in one run.

    python scripts/bench/safety_filter.py [--repeats 3] [--out docs/safety_filter.md]

- cost: swap-10 and swap-32 with contact-free orca-bias plans, executed with the filter off and on,
  interleaved (off, on, off, on, ...) so both see the same machine load; real-time factor from wall
  and from CPU time (other processes share the cores), medians. With nothing close the filter never
  intervenes and the trajectories are bit-identical; what remains is its per-step check.
- a worst case for cost: straight plans of swap-10 / swap-32, every robot in its QP for seconds.
- per-call cost of `SafetyFilter.solve` for 4, 10, 32 robots (nothing close / all pressing).
- effect: straight swap-4 / swap-6 (head-on through the centre) and shoves of 3-4 m/s toward a
  neighbour: contacts off vs on.
Prints every figure and writes them, with the setup, to --out.
"""

from __future__ import annotations

import argparse
import statistics
import timeit
from dataclasses import replace
from pathlib import Path

import numpy as np
from stopwatch import measure  # this folder's helper

from controllers.safety import SafetyFilter
from simplan.events import Event
from simplan.machine import machine_line
from simplan.plan import Plan
from simplan.registry import make_planner
from simplan.scenario import Scenario, builtin
from simplan.sim import execute
from simplan.startup import start
from simplan.timing import time_plan


def _run(scenario, ref, on: bool, settle_s=1.0):
    return measure(lambda: execute(scenario, ref, settle_s=settle_s, safety=SafetyFilter() if on else None))


def cost_rows(repeats: int) -> list[dict]:
    rows = []
    cases = (
        ("orca-bias", "swap-10"),
        ("orca-bias", "swap-32"),
        ("straight", "swap-10"),
        ("straight", "swap-32"),
    )
    for planner, name in cases:
        s = builtin(name)
        ref = time_plan(make_planner(planner).plan(s, seed=0), s.limits)
        res = {False: [], True: []}
        for _ in range(repeats):
            for on in (False, True):
                res[on].append(_run(s, ref, on))
        off_ex, on_ex = res[False][-1][0], res[True][-1][0]
        sim_s = off_ex.sim_seconds
        row = {"case": f"{name} · {planner}", "sim_s": sim_s}
        for on in (False, True):
            key = "on" if on else "off"
            row[f"rtf_wall_{key}"] = sim_s / statistics.median(r[1] for r in res[on])
            row[f"rtf_cpu_{key}"] = sim_s / statistics.median(r[2] for r in res[on])
        row["ratio_wall"] = row["rtf_wall_on"] / row["rtf_wall_off"]
        row["ratio_cpu"] = row["rtf_cpu_on"] / row["rtf_cpu_off"]
        row["interventions"] = on_ex.safety_filter["total_interventions"]
        row["identical"] = bool(np.array_equal(off_ex.positions, on_ex.positions))
        rows.append(row)
        print(
            f"  {row['case']:22s} RTF off {row['rtf_wall_off']:6.0f}x / on {row['rtf_wall_on']:6.0f}x wall "
            f"(ratio {row['ratio_wall']:.2f}), CPU {row['rtf_cpu_off']:6.0f}x / {row['rtf_cpu_on']:6.0f}x "
            f"(ratio {row['ratio_cpu']:.2f}); {row['interventions']} interventions, "
            f"trajectories identical: {row['identical']}",
            flush=True,
        )
    return rows


def per_call_rows() -> list[dict]:
    f = SafetyFilter().resolved(0.3)
    rows = []
    for n in (4, 10, 32):
        ang = np.linspace(0, 2 * np.pi, n, endpoint=False)
        ring = np.stack([np.cos(ang), np.sin(ang)], axis=1)
        u = np.zeros((n, 2))
        row = {"robots": n}
        # spread out at 1 m/s toward the centre (the quick bound settles it) / everyone at the margin
        # pressing inward (every robot solves its QP)
        cases = {
            "idle": (ring * max(3.0, 1.2 * n / np.pi), -ring),
            "close": (ring * 0.33 / np.sin(np.pi / n), -0.5 * ring),
        }
        for label, (pos, vel) in cases.items():
            res = f.solve(pos, vel, u)
            k = 300
            row[f"{label}_us"] = timeit.timeit(lambda p=pos, v=vel, a=u: f.solve(p, v, a), number=k) / k * 1e6
            row[f"{label}_changed"] = int(res.changed.sum())
        rows.append(row)
        print(
            f"  {n:2d} robots: {row['idle_us']:6.1f} µs nothing close ({row['idle_changed']} changed), "
            f"{row['close_us']:6.1f} µs all close ({row['close_changed']} changed)",
            flush=True,
        )
    return rows


def _hold(s, seconds=2.0):
    pos = np.repeat(np.asarray(s.starts, float)[:, None], 20, axis=1)
    return time_plan(Plan(positions=pos, dt=seconds / 19), s.limits)


def effect_rows() -> list[dict]:
    cases = []
    for name in ("swap-4", "swap-6"):
        s = builtin(name)
        cases.append(
            (f"{name} · straight (head-on)", s, time_plan(make_planner("straight").plan(s), s.limits))
        )
    for gap, dv in ((1.0, 3.0), (1.2, 4.0), (1.5, 3.0), (1.0, 4.0)):
        s = Scenario("push", np.array([[-gap, 0.0], [0.0, 0.0]]), np.array([[-gap, 0.0], [0.0, 0.0]]))
        s = replace(s, events=(Event("push", 0.5, robot=0, dv=(dv, 0.0)),))
        cases.append((f"push {dv:.0f} m/s toward a robot {gap} m away", s, _hold(s)))
    rows = []
    for label, s, ref in cases:
        off, on = _run(s, ref, False)[0], _run(s, ref, True)[0]
        sf = on.safety_filter
        row = {
            "case": label,
            "contacts_off": len(off.contacts),
            "contacts_on": len(on.contacts),
            "min_dist_off": off.min_robot_distance_m,
            "min_dist_on": on.min_robot_distance_m,
            "reached_off": sum(off.reached),
            "reached_on": sum(on.reached),
            "robots": s.n_robots,
            "interventions": sf["total_interventions"],
            "fallback": sum(sf["fallback_steps"]),
        }
        rows.append(row)
        print(
            f"  {label:40s} contacts {row['contacts_off']} → {row['contacts_on']}, min distance "
            f"{row['min_dist_off']:.3f} → {row['min_dist_on']:.3f} m, goals {row['reached_off']} → "
            f"{row['reached_on']}/{s.n_robots}, {row['interventions']} interventions "
            f"({row['fallback']} at the authority limit)",
            flush=True,
        )
    return rows


def write_doc(path: Path, machine: str, repeats: int, cost, calls, effect) -> None:
    f = SafetyFilter().resolved(0.3)
    lines = [
        "# Safety filter (CBF) at control rate",
        "",
        "`controllers/safety.py`, off by default: `Simulation(..., safety=SafetyFilter())`, "
        "`execute(..., safety=)`, `run_closed_loop(..., safety_filter=True)`, "
        "`simplan run|execute --safety-filter`.",
        "Each 10 ms control step it replaces the PD command (as an acceleration) of every robot whose "
        "double-integrator barrier constraint (Wang, Ames, Egerstedt 2017) is violated by the closest "
        "command that satisfies it, within ‖u‖ ≤ a_max; robot pairs split each constraint equally, "
        "obstacles (including appeared ones) and stopped robots are avoided by the robot alone. "
        "Rows without an active constraint keep the controller's force bit for bit.",
        "",
        f"Defaults: margin {f.margin} m (centre distance ≥ 2r + margin), a_max {f.a_max:.1f} m/s² "
        f"(0.9 × force limit / mass), γ = {f.gamma}, sensing range {f.sensing_range} m.",
        "report.json: `execution.safety_filter` = the config plus `interventions` (per robot: control "
        "steps where the command was changed), `fallback_steps` (of those: QP infeasible or inside the "
        "margin, so maximal braking/separation), `total_interventions`, `min_barrier` (per robot, lowest "
        "h evaluated; null when a cheap bound proved every constraint slack all along). Absent when off.",
        "",
        f"Generated by `python scripts/bench/safety_filter.py --repeats {repeats}`; {machine}",
        "",
        "## Cost (real-time factor = sim s / s, off and on interleaved, medians)",
        "",
        "| case | sim s | RTF off (wall) | RTF on (wall) | on/off | RTF off (CPU) | RTF on (CPU) | on/off "
        "| interventions | identical |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in cost:
        lines.append(
            f"| {r['case']} | {r['sim_s']:.1f} | {r['rtf_wall_off']:.0f} | {r['rtf_wall_on']:.0f} | "
            f"{r['ratio_wall']:.2f} | {r['rtf_cpu_off']:.0f} | {r['rtf_cpu_on']:.0f} | {r['ratio_cpu']:.2f} | "
            f"{r['interventions']} | {'yes' if r['identical'] else 'no'} |"
        )
    lines += [
        "",
        "Per call of `SafetyFilter.solve` (µs; nothing close: robots ≥ 3 m apart closing at 1 m/s; all close: "
        "every robot at the margin pressing inward, so every robot solves its QP):",
        "",
        "| robots | nothing close | all close |",
        "|---|---|---|",
    ]
    lines += [f"| {r['robots']} | {r['idle_us']:.0f} | {r['close_us']:.0f} |" for r in calls]
    lines += [
        "",
        "## Effect",
        "",
        "| case | contacts off → on | min distance off → on (m) | goals reached off → on | interventions "
        "| at the authority limit |",
        "|---|---|---|---|---|---|",
    ]
    for r in effect:
        lines.append(
            f"| {r['case']} | {r['contacts_off']} → {r['contacts_on']} | {r['min_dist_off']:.3f} → "
            f"{r['min_dist_on']:.3f} | {r['reached_off']} → {r['reached_on']} of {r['robots']} | "
            f"{r['interventions']} | {r['fallback']} |"
        )
    lines += [
        "",
        "Reading it:",
        "- The filter is a safety layer, not a planner: straight head-on swaps become contact-free but "
        "stay deadlocked at the margin (symmetric, nothing breaks the tie); goals are the planner's job.",
        "- A shove is survivable when braking at the combined authority can still stop the pair before "
        "the margin (barrier h ≥ 0 at the push): 3 m/s toward a robot 1.0 m away (h = 0.17) is; 4 m/s at "
        "1.0 m (h < 0) is beyond the actuators and the filter then only brakes flat out. At 1.5 m, "
        "3 m/s needs no filter: the saturated PD alone (8 m/s²) stops in 0.56 m.",
        "- Cost: with nothing close a quick bound (closest pair, fastest robot, largest command) settles "
        "the step in a few array operations; otherwise every pair's barrier is evaluated as (N, N) "
        "arrays, and each robot with a violated row solves its 2D QP exactly in plain Python (tens of µs "
        "each), which dominates when every robot presses on a neighbour (straight swaps).",
        "- The pushed robot's own PD usually brakes harder (8 m/s², saturated) than its half of the "
        "constraint needs, so it is the neighbour that the filter moves.",
        "",
    ]
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(lines))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--out", default="docs/safety_filter.md")
    args = ap.parse_args()
    start()
    machine = machine_line()
    print(machine)
    print("cost (RTF = sim s per wall s; off/on interleaved)")
    cost = cost_rows(args.repeats)
    print("per call")
    calls = per_call_rows()
    print("effect")
    effect = effect_rows()
    write_doc(Path(args.out), machine, args.repeats, cost, calls, effect)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
