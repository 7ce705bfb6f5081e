"""Executed makespan / lower bound, per-robot vs team timing side by side (issue #15).

    python scripts/bench/bench_makespan.py --seeds 0-2 --out docs/makespan.md

For every scenario × planner × seed one plan is made, then timed with each timing (`team`, `robots`) and
executed in MuJoCo: the executed makespan is when the last robot is within the goal tolerance (0.1 m) for
good; the lower bound is the slowest robot alone, straight start → goal at the scenario's limits, rest to
rest; contacts are MuJoCo's. Also: the closed loop with one robot slowed to 0.3 m/s on a scene of two
separate swaps (robots 2 and 3 never meet the slowed robot 0), finish times against the undisturbed run.
Timing costs are CPU seconds (time.process_time: honest on a shared machine), side by side in one run.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import sys
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402
from stopwatch import measure  # noqa: E402  (this folder's helper)

from simplan.execution import settle_times  # noqa: E402

SCENARIOS = [
    "swap-4",
    "swap-6",
    "swap-8",
    "swap-10",
    "obstacle-swap-4",
    "field-6-s0",
    "field-8-s2",
    "field-8-s3",
]
PLANNERS = ["diffusion", "orca-bias", "prioritized-astar"]
TIMINGS = ["team", "robots"]
# same plan for every seed (checked: bit-identical); prioritized-astar draws its extra priority orders
# from the seed since the tenth session, so it runs every seed
DETERMINISTIC = {"orca-bias"}
GOAL_TOL = 0.1
NOTES_MARK = "<!-- notes: kept when the tables are regenerated -->"
SPEED_HEADING = "## Cost of the timing itself"  # the section's heading starts so (its detail may change)


def run_cell(scenario_name: str, planner: str, seed: int) -> list[dict]:
    from simplan import pipeline
    from simplan.bench import Variant
    from simplan.loaders import load_scenario
    from simplan.sim import execute
    from simplan.timing import time_plan

    scenario = load_scenario(scenario_name)
    variant = Variant.parse(planner)  # `simplan bench`'s syntax, e.g. diffusion:keep_clearance=1
    plan, _ = pipeline.make_plan(scenario, variant.planner, seed=seed, **variant.options)
    rows = []
    for timing in TIMINGS:
        ref, _, cpu = measure(lambda timing=timing: time_plan(plan, scenario.limits, timing=timing))
        ex = execute(scenario, ref)
        done = ex.settle_times(scenario.goals)  # (execute's goal tolerance: GOAL_TOL)
        bound = ref.info["lower_bound_s"]
        d = ex.to_dict()
        rows.append(
            {
                "scenario": scenario_name,
                "planner": planner,
                "seed": seed,
                "timing": timing,
                "used": ref.method,
                "fallback": ref.info["fallback"],
                "proof_ok": ref.info["proof"]["ok"],
                "reference_makespan_s": float(ref.finish_times().max()),
                "executed_makespan_s": float(done.max()),
                "lower_bound_s": bound,
                "ratio": float(done.max()) / bound,
                "contacts": d["robot_robot_contacts"] + d["robot_obstacle_contacts"],
                "timing_ms": 1e3 * cpu,
            }
        )
    return rows


def two_swaps():
    """Two head-on pairs 8 m apart: robots 0/1 on the left, 2/3 on the right."""
    from simplan.scenario import Scenario

    starts = np.array([[-6.0, -2.0], [-6.0, 2.0], [2.0, -2.0], [2.0, 2.0]])
    goals = np.array([[-6.0, 2.0], [-6.0, -2.0], [2.0, 2.0], [2.0, -2.0]])
    return Scenario(name="two-swaps", starts=starts, goals=goals)


class _Track:
    """on_frame callback: the robots' positions at 100 Hz of sim time."""

    fps = 100.0

    def __init__(self):
        self.times, self.positions = [], []

    def __call__(self, sim):
        self.times.append(sim.time)
        self.positions.append(sim.positions())


def closed_loop_finish(planner_name: str, seed: int, timing: str, slowed: bool) -> tuple[np.ndarray, int]:
    """Per-robot finish times and contacts of one closed-loop run on two_swaps()."""
    from simplan.events import Event
    from simplan.loop import LoopConfig, run_closed_loop
    from simplan.registry import make_planner

    sc = two_swaps()
    if slowed:
        sc = dataclasses.replace(sc, events=(Event("speed_limit", 0.5, robot=0, v_max=0.3),))
    track = _Track()
    cfg = LoopConfig(safety_filter=True, timing=timing, time_limit=60.0)
    res = run_closed_loop(sc, make_planner(planner_name), cfg, seed=seed, video=track)
    ex = res.report["execution"]
    done = settle_times(np.array(track.times), np.stack(track.positions, axis=1), sc.goals, GOAL_TOL)
    return done, ex["robot_robot_contacts"] + ex["robot_obstacle_contacts"]


def parse_seeds(text: str) -> list[int]:
    if "-" in text:
        a, b = text.split("-")
        return list(range(int(a), int(b) + 1))
    return [int(x) for x in text.split(",")]


def write_markdown(
    rows: list[dict], loop_rows: list[dict], out: Path, command: str
) -> None:
    lines = [
        "# Makespan: per-robot vs team timing (issue #15)",
        "",
        f"Reproduce: `{command}` (machine shared with other jobs; timing ms are CPU milliseconds).",
        "",
        "Executed makespan (last robot within 0.1 m of its goal for good, MuJoCo) / lower bound (slowest",
        "robot alone, straight, at the limits, rest to rest). Worst and mean over seeds; contacts summed.",
        "",
        "| scenario | planner | seeds | team worst / mean | robots worst / mean | robots used (of seeds) "
        "| contacts team / robots | timing ms team / robots (max) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    keys = sorted({(r["scenario"], r["planner"]) for r in rows}, key=lambda k: (SCENARIOS.index(k[0]), k[1]))
    for sc, pl in keys:
        cell = {
            t: [r for r in rows if r["scenario"] == sc and r["planner"] == pl and r["timing"] == t]
            for t in TIMINGS
        }
        te, ro = cell["team"], cell["robots"]
        # runs whose plan never gets every robot to its goal (the plan fails, whatever the timing) are
        # counted, not averaged
        ratio = {t: [r["ratio"] for r in cell[t] if np.isfinite(r["ratio"])] for t in TIMINGS}
        failed = sum(not np.isfinite(r["ratio"]) for r in te)

        def stat(x):
            return f"{max(x):.2f} / {np.mean(x):.2f}" if x else "–"

        lines.append(
            f"| {sc} | {pl} | {len(te)}{f' ({failed} plan fails)' if failed else ''} | {stat(ratio['team'])} "
            f"| {stat(ratio['robots'])} "
            f"| {sum(r['used'] == 'robots' for r in ro)}/{len(ro)} "
            f"| {sum(r['contacts'] for r in te)} / {sum(r['contacts'] for r in ro)} "
            f"| {max(r['timing_ms'] for r in te):.0f} / {max(r['timing_ms'] for r in ro):.0f} |"
        )
    if loop_rows:
        lines += [
            "",
            "## Closed loop, robot 0 slowed to 0.3 m/s at t = 0.5 s (two separate swaps; robots 2, 3 never meet it)",
            "",
            "Finish time of robots 2 and 3 (the later of the two), slowed run / undisturbed run, and robot 0's.",
            "",
            "| planner | seed | timing | robots 2–3 undisturbed s | robots 2–3 slowed s | ratio | robot 0 slowed s "
            "| contacts |",
            "|---|---|---|---|---|---|---|---|",
        ]
        for r in loop_rows:
            lines.append(
                f"| {r['planner']} | {r['seed']} | {r['timing']} | {r['far_base']:.2f} | {r['far_slow']:.2f} "
                f"| {r['far_slow'] / r['far_base']:.2f} | {r['slow_robot']:.2f} | {r['contacts']} |"
            )
    notes = ""
    if out.exists() and NOTES_MARK in out.read_text():  # hand-written findings below the tables survive
        head, notes = out.read_text().split(NOTES_MARK, 1)
        if f"\n{SPEED_HEADING}" in head:  # and so does the timing-cost section (scripts/bench/timing_speed.py)
            lines += ["", SPEED_HEADING + head.split(f"\n{SPEED_HEADING}", 1)[1].rstrip()]
    out.write_text("\n".join(lines) + "\n\n" + NOTES_MARK + notes)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="0-2")
    ap.add_argument("--scenarios", default=",".join(SCENARIOS))
    ap.add_argument("--planners", default=",".join(PLANNERS))
    ap.add_argument(
        "--deterministic-seeds",
        default="0",
        help="seeds for orca-bias, whose plans do not depend on the seed",
    )
    ap.add_argument(
        "--loop-planners", default="orca-bias", help="planners of the closed-loop part, commas ('' skips it)"
    )
    ap.add_argument("--out", default="docs/makespan.md")
    args = ap.parse_args(argv)
    seeds = parse_seeds(args.seeds)
    rows = []
    for sc in args.scenarios.split(","):
        for pl in args.planners.split(","):
            for seed in parse_seeds(args.deterministic_seeds) if pl in DETERMINISTIC else seeds:
                for r in run_cell(sc, pl, seed):
                    rows.append(r)
                    print(
                        f"{sc:16s} {pl:18s} seed {seed} {r['timing']:6s} ({r['used']:6s}) executed "
                        f"{r['executed_makespan_s']:6.2f} s = {r['ratio']:.2f}× bound, contacts {r['contacts']}, "
                        f"timing {r['timing_ms']:.0f} ms",
                        flush=True,
                    )
    loop_rows = []
    for loop_planner in filter(None, args.loop_planners.split(",")):
        for seed in parse_seeds(args.deterministic_seeds) if loop_planner in DETERMINISTIC else seeds:
            for timing in TIMINGS:
                base, c0 = closed_loop_finish(loop_planner, seed, timing, slowed=False)
                slow, c1 = closed_loop_finish(loop_planner, seed, timing, slowed=True)
                r = {
                    "planner": loop_planner,
                    "seed": seed,
                    "timing": timing,
                    "far_base": float(base[2:].max()),
                    "far_slow": float(slow[2:].max()),
                    "slow_robot": float(slow[0]),
                    "contacts": c0 + c1,
                }
                loop_rows.append(r)
                print(
                    f"closed loop seed {seed} {timing}: robots 2-3 {r['far_base']:.2f} → {r['far_slow']:.2f} s",
                    flush=True,
                )
    command = "python scripts/bench/bench_makespan.py " + " ".join(argv if argv is not None else sys.argv[1:])
    Path(args.out).with_suffix(".json").write_text(
        json.dumps({"cells": rows, "closed_loop": loop_rows}, indent=1)
    )
    write_markdown(rows, loop_rows, Path(args.out), command.strip())
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
