"""Reproduce the paper's Table I (swap 4/6/8/10 × Uniform-Sparse 30/15/6) over seeds, plus MuJoCo results.

    python scripts/paper/table1.py --seeds 0-9 --preset default --out docs/table1

Every cell is a full `simplan` pipeline run (plan → ruckig → MuJoCo) kept under OUT/cells, so the script
resumes. Writes OUT/table1.md and OUT/table1.csv with the paper's numbers in adjacent columns.
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path

import numpy as np

from simplan.bench import Variant, parse_seeds, run_bench
from simplan.startup import start

# Table I of the paper: (agents, waypoints) → (len max, mean, min, min dist)
PAPER = {
    (4, 30): (6.676, 6.391, 6.253, 1.018),
    (4, 15): (7.022, 6.594, 6.266, 1.032),
    (4, 6): (7.178, 6.646, 6.242, 1.073),
    (6, 30): (6.839, 6.558, 6.264, 0.955),
    (6, 15): (7.160, 6.726, 6.314, 0.972),
    (6, 6): (8.084, 7.277, 6.633, 0.964),
    (8, 30): (7.431, 6.784, 6.242, 0.901),
    (8, 15): (7.777, 6.900, 6.213, 0.940),
    (8, 6): (8.526, 7.359, 6.486, 0.966),
    (10, 30): (9.504, 8.796, 8.188, 0.705),
    (10, 15): (9.432, 8.808, 8.265, 0.806),
    (10, 6): (10.014, 8.917, 8.231, 0.904),
}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="0-9")
    ap.add_argument("--preset", default="default", help="diffusion preset (default | fast | paper)")
    ap.add_argument("--agents", default="4,6,8,10")
    ap.add_argument("--waypoints", default="30,15,6")
    ap.add_argument("--out", default="docs/table1")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--weights", default=None, help="diffusion weights (default: the shipped default)")
    args = ap.parse_args()
    start()

    agents = [int(a) for a in args.agents.split(",")]
    waypoints = [int(k) for k in args.waypoints.split(",")]
    seeds = parse_seeds(args.seeds)
    out = Path(args.out)
    weights = {"weights": args.weights} if args.weights else {}
    variants = {
        k: Variant("diffusion", {"prior": f"uniform-sparse:{k}", "preset": args.preset, **weights}, f"us{k}-{args.preset}")
        for k in waypoints
    }
    rows = run_bench([f"swap-{n}" for n in agents], list(variants.values()), seeds, out, workers=args.workers)

    table = []
    for n in agents:
        for k in waypoints:
            rs = [r for r in rows if r["scenario"] == f"swap-{n}" and r["planner"] == variants[k].name]
            ok = [r for r in rs if not r.get("error")]

            def ms(col, rs=ok):
                v = np.array([r[col] for r in rs], float)
                return f"{v.mean():.3f} ± {v.std():.3f}" if len(v) else "–"

            p = PAPER.get((n, k), (np.nan,) * 4)
            table.append(
                {
                    "agents": n,
                    "waypoints": k,
                    "seeds": len(rs),
                    "len_max": ms("length_max_m"),
                    "paper_len_max": p[0],
                    "len_mean": ms("length_mean_m"),
                    "paper_len_mean": p[1],
                    "len_min": ms("length_min_m"),
                    "paper_len_min": p[2],
                    "min_dist": ms("planned_min_dist_m"),
                    "min_dist_worst": f"{min((r['planned_min_dist_m'] for r in ok), default=np.nan):.3f}",
                    "paper_min_dist": p[3],
                    "mujoco_success": f"{sum(bool(r['success']) for r in rs)}/{len(rs)}",
                    "contacts": sum(r.get("contacts", 0) for r in ok),
                    "goals_reached": f"{sum(r.get('reached', 0) for r in ok)}/{n * len(rs)}",
                    "exec_min_dist": ms("executed_min_dist_m"),
                    "plan_s": ms("plan_wall_s"),
                }
            )
    out.mkdir(parents=True, exist_ok=True)
    with (out / "table1.csv").open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(table[0]))
        w.writeheader()
        w.writerows(table)
    lines = [
        f"# Table I — swap tasks, Uniform-Sparse priors (preset `{args.preset}`, seeds {args.seeds}"
        + (f", weights `{args.weights}`)" if args.weights else ")"),
        "",
        "Ours: mean ± std over seeds; paper: the single numbers of its Table I. Min dist = planned minimum centre",
        "distance (between waypoints too); 'worst' = smallest over seeds. MuJoCo: contact-free with all goals reached.",
        "",
        "| agents | K | len max (paper) | len mean (paper) | len min (paper) | min dist (paper) | worst min dist "
        "| MuJoCo success | contacts | goals | executed min dist | plan s |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for t in table:
        lines.append(
            f"| {t['agents']} | {t['waypoints']} | {t['len_max']} ({t['paper_len_max']}) | {t['len_mean']} "
            f"({t['paper_len_mean']}) | {t['len_min']} ({t['paper_len_min']}) | {t['min_dist']} "
            f"({t['paper_min_dist']}) | {t['min_dist_worst']} | {t['mujoco_success']} | {t['contacts']} "
            f"| {t['goals_reached']} | {t['exec_min_dist']} | {t['plan_s']} |"
        )
    (out / "table1.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
