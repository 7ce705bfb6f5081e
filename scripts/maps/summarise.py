"""Per-family table of the map benchmark from `simplan bench` cell reports → markdown.

    python scripts/maps/summarise.py runs/maps-diff runs/maps-base > docs/maps/table.md

Success is the bench's own (contact-free in MuJoCo, every goal reached, and the plan passed the exact
check). Cells written before `plan.feasible` existed get it from their plan metrics instead: exact
closed-form robot distance and 2 cm-sampled obstacle clearance against 2r + check and r + check.
"""

from __future__ import annotations

import json
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np

from simplan.feasibility import MARGINS, TOLERANCE_M

FAMILIES = {
    "a": "(a) random fields",
    "b": "(b) doorways, corridors, bottlenecks",
    "c": "(c) rooms and doors, warehouse shelves",
    "d": "(d) highways in walls",
    "e": "(e) four blocks, 16–100 robots",
}


def feasible(rep: dict) -> bool:
    pl = rep["plan"]
    if "feasible" in pl:
        return bool(pl["feasible"])
    r = rep["scenario_spec"]["robot_radius"]
    d, c = pl["min_robot_distance_m"], pl["min_obstacle_clearance_m"]
    ok_d = d is None or d >= 2 * r + MARGINS.check - TOLERANCE_M
    ok_c = c is None or c >= r + MARGINS.check - TOLERANCE_M
    return ok_d and ok_c


def load(dirs) -> list[dict]:
    rows = []
    for d in dirs:
        for f in sorted(Path(d, "cells").glob("*.json")):
            rep = json.loads(f.read_text())
            name = Path(rep["scenario"]).stem
            row = {"file": name, "family": name[0], "planner": rep["planner"], "seed": rep["seed"]}
            if rep.get("error"):
                rows.append(row | {"success": False, "error": rep["error"]})
                continue
            ex, pl = rep["execution"], rep["plan"]
            physics = (
                ex["robot_robot_contacts"] == 0 and ex["robot_obstacle_contacts"] == 0 and all(ex["reached"])
            )
            info = pl.get("planner_info", {})
            rows.append(
                row
                | {
                    "success": physics and feasible(rep),
                    "feasible": feasible(rep),
                    "physics_ok": physics,
                    "plan_dist": pl["min_robot_distance_m"],
                    "exec_dist": ex["min_robot_distance_m"],
                    "plan_clear": pl["min_obstacle_clearance_m"],
                    "radius": rep["scenario_spec"]["robot_radius"],
                    "makespan": rep["timing"]["duration_s"],
                    "wall": pl["wall_seconds"],
                    "cand": (info.get("candidates_feasible"), info.get("candidates")),
                    # refined / raw / repaired / prior: which plan the diffusion planner handed on
                    "chosen": str(info.get("chosen_candidate", "")).split(" ")[0] or None,
                }
            )
    return rows


def mean(vals):
    vals = [v for v in vals if v is not None]
    return float(np.mean(vals)) if vals else float("nan")


def chosen(rows: list[dict]) -> str:
    """'refined 2, prior 1': how often each kind of plan was handed on (diffusion cells only)."""
    kinds = [r["chosen"] for r in rows if r.get("chosen")]
    return ", ".join(f"{k} {kinds.count(k)}" for k in sorted(set(kinds))) or "–"


def chosen_share(rows: list[dict]) -> str:
    kinds = [r["chosen"] for r in rows if r.get("chosen")]
    if not kinds:
        return ""
    return "Plans handed on by diffusion: " + ", ".join(
        f"{k} {kinds.count(k)}/{len(kinds)} ({100 * kinds.count(k) / len(kinds):.0f} %)" for k in sorted(set(kinds))
    ) + " (refined: a refined sample; raw: an unrefined sample; repaired: a sample refined twice; prior: the prior planner's own plan).\n"


def table(rows: list[dict]) -> str:
    planners = sorted({r["planner"] for r in rows})
    out = ["| family | files | " + " | ".join(f"{p} success" for p in planners) + " |"]
    out.append("|---|---|" + "---|" * len(planners))
    for fam, label in FAMILIES.items():
        fr = [r for r in rows if r["family"] == fam]
        cells = []
        for p in planners:
            pr = [r for r in fr if r["planner"] == p]
            ok = sum(r["success"] for r in pr)
            cells.append(f"{ok}/{len(pr)} ({100 * ok / max(len(pr), 1):.0f} %)" if pr else "–")
        out.append(f"| {label} | {len({r['file'] for r in fr})} | " + " | ".join(cells) + " |")
    tot = []
    for p in planners:
        pr = [r for r in rows if r["planner"] == p]
        ok = sum(r["success"] for r in pr)
        tot.append(f"**{ok}/{len(pr)} ({100 * ok / max(len(pr), 1):.1f} %)**")
    out.append(f"| all | {len({r['file'] for r in rows})} | " + " | ".join(tot) + " |")
    out += ["", chosen_share(rows)]
    out += [
        "| file | planner | success | feasible plans | planned min dist − 2r (m) | executed min dist − 2r (m) "
        "| planned clearance − r (m) | makespan (s) | plan wall (s) | candidates feasible | plan handed on |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    groups = defaultdict(list)
    for r in rows:
        groups[(r["file"], r["planner"])].append(r)
    for (f, p), rs in sorted(groups.items()):
        ok = [r for r in rs if "error" not in r]
        errs = [r["error"] for r in rs if "error" in r]
        cand = [r["cand"] for r in ok if r["cand"][0] is not None]
        rad = ok[0]["radius"] if ok else 0.0

        def m(key, sub=0.0, fmt=".2f", ok=ok):
            v = mean([r[key] for r in ok])
            return "–" if not np.isfinite(v) else format(v - sub, fmt)

        out.append(
            f"| {f} | {p} | {sum(r['success'] for r in rs)}/{len(rs)}"
            + (f" ({len(errs)}× {errs[0][:24]})" if errs else "")
            + f" | {sum(r['feasible'] for r in ok)}/{len(rs)} | {m('plan_dist', 2 * rad, '.3f')} "
            f"| {m('exec_dist', 2 * rad, '.3f')} | {m('plan_clear', rad, '.3f')} | {m('makespan', fmt='.1f')} "
            f"| {m('wall')} | {sum(c[0] for c in cand)}/{sum(c[1] for c in cand) if cand else '–'} "
            f"| {chosen(ok)} |"
        )
    return "\n".join(out) + "\n"


if __name__ == "__main__":
    print(table(load(sys.argv[1:])), end="")
