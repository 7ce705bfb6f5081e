"""Which priority orders prioritized-astar tries, and what it costs: plan every map file of up to
ORDER_ROBOTS robots (the teams that try several orders) per seed, and write one JSON line per cell: a
hash of the plan (positions and dt, bitwise), its proven makespan by the default (robots) timing, the CPU
seconds of the plan, the orders tried, why the order search stopped, and the expansions of each order's
attempts (the first order's and each extra one's). docs/maps.md, eleventh session.

    python scripts/maps/order_budget.py --seeds 0-2 --out runs/orders-after.jsonl [--option k=v ...]
    python scripts/maps/order_budget.py --compare runs/orders-before.jsonl runs/orders-after.jsonl
    python scripts/maps/order_budget.py --compare-bench BENCH_BEFORE BENCH_AFTER   (`simplan bench` folders)

Run the first form on two checkouts (before and after a change) and compare: per cell, whether the plan
is bitwise the same, both makespans, both CPU seconds; and the largest ratio of the extra orders'
expansions to the first order's (what an expansion budget relative to the first order must allow).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import time
from pathlib import Path

from planners.prioritized_astar import PrioritizedAStarPlanner
from planners.prioritized_astar.planner import ORDER_ROBOTS
from simplan.loaders import load_scenario
from simplan.startup import apply_thread_policy
from simplan.timing import proven_makespan_s

SCENARIOS = Path("scripts/maps/scenarios")


def seeds_of(text: str) -> list[int]:
    lo, _, hi = text.partition("-")
    return list(range(int(lo), int(hi or lo) + 1))


def plan_cells(args) -> None:
    options = dict(item.split("=", 1) for item in args.option)
    files = [f for f in sorted(SCENARIOS.glob("*.yaml")) if load_scenario(str(f)).n_robots <= ORDER_ROBOTS]
    if args.files:
        files = [f for f in files if any(part in f.stem for part in args.files.split(","))]
    out = args.out.open("w") if args.out else None
    for f in files:
        scenario = load_scenario(str(f))
        for seed in seeds_of(args.seeds):
            planner = PrioritizedAStarPlanner(**options)
            per_order = []
            restarts = planner._restarts

            def counted(*a, _restarts=restarts, _log=per_order, **k):
                out_ = _restarts(*a, **k)
                _log.append(int(out_[2]))
                return out_

            planner._restarts = counted
            cpu = time.process_time()
            plan = planner.plan(scenario, seed=seed)
            cpu = time.process_time() - cpu
            info = plan.info
            digest = hashlib.sha256(plan.positions.tobytes() + repr(float(plan.dt)).encode()).hexdigest()[:16]
            row = {
                "file": f.stem, "seed": seed, "robots": scenario.n_robots, "plan": digest,
                "makespan_s": proven_makespan_s(plan, scenario.limits, timing="robots"),
                "cpu_s": round(cpu, 3), "orders_tried": info["priority_orders_tried"], "stop": info["stop"],
                "order_stop": info.get("order_stop"), "failed": len(info["failed_robots"]),
                "first_expansions": per_order[0], "extra_expansions": per_order[1:],
            }
            print(json.dumps(row), flush=True)
            if out:
                out.write(json.dumps(row) + "\n")
                out.flush()


def compare(before_path: Path, after_path: Path) -> None:
    def rows(path):
        return {(r["file"], r["seed"]): r for r in map(json.loads, path.read_text().splitlines())}

    before, after = rows(before_path), rows(after_path)
    same = 0
    print("| file | seed | same plan | makespan before s | after s | CPU before s | after s | orders before | after | stop |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for key in sorted(before):
        b, a = before[key], after.get(key)
        if a is None:
            continue
        same += a["plan"] == b["plan"]
        print(f"| {key[0]} | {key[1]} | {'yes' if a['plan'] == b['plan'] else '**no**'} | {b['makespan_s']:.2f} | "
              f"{a['makespan_s']:.2f} | {b['cpu_s']:.1f} | {a['cpu_s']:.1f} | {b['orders_tried']} | {a['orders_tried']} | "
              f"{a.get('order_stop') or a['stop']} |")
    common = [k for k in before if k in after]
    cpu_b, cpu_a = (sum(d[k]["cpu_s"] for k in common) for d in (before, after))
    print(f"\n{same}/{len(common)} cells bitwise the same plan; CPU s {cpu_b:.1f} before, {cpu_a:.1f} after")
    ratios = sorted(((sum(r["extra_expansions"]) / max(r["first_expansions"], 1), k) for k, r in before.items()), reverse=True)
    print("largest (extra orders' expansions / first order's) before:",
          ", ".join(f"{k[0]} s{k[1]} {x:.1f}" for x, k in ratios[:8]))


def compare_bench(before_dir: Path, after_dir: Path) -> None:
    """The prioritized-astar cells of two `simplan bench` folders: success, the priority kept, orders
    tried, the executed timing's makespan, plan wall seconds."""
    def cells(folder):
        out = {}
        for f in sorted(Path(folder, "cells").glob("*prioritized-astar*.json")):
            rep = json.loads(f.read_text())
            if not rep.get("error"):
                out[(Path(rep["scenario"]).stem, rep["seed"])] = rep
        return out

    before, after = cells(before_dir), cells(after_dir)
    common = sorted(set(before) & set(after))
    fields = {"success": lambda r: r["success"], "priority": lambda r: r["plan"]["planner_info"]["priority"],
              "orders": lambda r: r["plan"]["planner_info"]["priority_orders_tried"],
              "makespan": lambda r: r["timing"]["makespan_s"]}
    for name, get in fields.items():
        differ = [k for k in common if get(before[k]) != get(after[k])]
        print(f"{name}: {len(common) - len(differ)}/{len(common)} cells the same" + (f"; differ: {differ}" if differ else ""))
    wall = [sum(d[k]["plan"]["wall_seconds"] for k in common) for d in (before, after)]
    print(f"successes {sum(before[k]['success'] for k in common)} before, {sum(after[k]['success'] for k in common)} after; "
          f"plan wall s {wall[0]:.1f} before, {wall[1]:.1f} after (the machines' load differs)")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", default="0-2")
    ap.add_argument("--files", default="", help="comma-separated parts of file names (default: every file)")
    ap.add_argument("--option", action="append", default=[], help="a planner option k=v (repeatable)")
    ap.add_argument("--out", type=Path, default=None)
    ap.add_argument("--compare", nargs=2, type=Path, metavar=("BEFORE", "AFTER"))
    ap.add_argument("--compare-bench", nargs=2, type=Path, metavar=("BEFORE", "AFTER"))
    args = ap.parse_args()
    if args.compare:
        compare(*args.compare)
        return
    if args.compare_bench:
        compare_bench(*args.compare_bench)
        return
    apply_thread_policy()
    plan_cells(args)


if __name__ == "__main__":
    main()
