"""The bench's tables and plots, recomputed from saved cell reports (see simplan.bench).

One flat row per cell, then per (scenario, planner) the success rate and mean ± std over seeds, as CSV
and markdown (with the machines that computed the cells), and plots against the number of robots.
"""

from __future__ import annotations

import math
import os
import re
from pathlib import Path

import numpy as np


def machine_label(machine: dict | None) -> str | None:
    if not machine:
        return None
    return f"{machine['host']} ({machine['cpu']}, {machine['cores']} cores)"


def row_from_report(rep: dict) -> dict:
    """One flat table row, recomputed from a saved cell report."""
    row = {
        "scenario": rep["scenario"],
        "planner": rep["planner"],
        "seed": rep["seed"],
        "error": rep.get("error"),
        "machine": machine_label(rep.get("machine")),
    }
    if rep.get("error"):
        return row | {"success": False}
    pl, tm, ex = rep["plan"], rep["timing"], rep["execution"]
    return row | {
        "robots": rep["robots"],
        "success": rep["success"],
        "contacts": ex["robot_robot_contacts"] + ex["robot_obstacle_contacts"],
        "robot_robot_contacts": ex["robot_robot_contacts"],
        "robot_obstacle_contacts": ex["robot_obstacle_contacts"],
        "reached": int(sum(ex["reached"])),
        "planned_min_dist_m": pl["min_robot_distance_m"],
        "executed_min_dist_m": ex["min_robot_distance_m"],
        "min_obstacle_clearance_m": pl["min_obstacle_clearance_m"],
        "length_max_m": pl["length_m"]["max"],
        "length_mean_m": pl["length_m"]["mean"],
        "length_min_m": pl["length_m"]["min"],
        "makespan_s": tm["duration_s"],
        "stretch": tm["stretch"],
        "plan_wall_s": pl["wall_seconds"],
        "sim_rtf": ex["sim_seconds"] / max(ex["wall_seconds"], 1e-9),
    }


def aggregate(rows: list[dict]) -> list[dict]:
    """Per (scenario, planner): success rate and mean ± std of the numeric columns over seeds."""
    groups: dict[tuple, list[dict]] = {}
    for r in rows:
        groups.setdefault((r["scenario"], r["planner"]), []).append(r)
    out = []
    for (s, p), rs in groups.items():
        ok = [r for r in rs if not r.get("error")]
        agg = {"scenario": s, "planner": p, "seeds": len(rs), "errors": len(rs) - len(ok)}
        agg["success_rate"] = sum(bool(r["success"]) for r in rs) / len(rs)
        for col in (
            "contacts",
            "planned_min_dist_m",
            "executed_min_dist_m",
            "length_max_m",
            "length_mean_m",
            "length_min_m",
            "makespan_s",
            "plan_wall_s",
            "sim_rtf",
        ):
            vals = [r[col] for r in ok if r.get(col) is not None and math.isfinite(r[col])]
            agg[col] = (float(np.mean(vals)), float(np.std(vals))) if vals else (None, None)
        out.append(agg)
    return out


def write_tables(rows: list[dict], out_dir: Path, title: str = "simplan bench") -> tuple[Path, Path]:
    import csv

    csv_path, md_path = out_dir / "results.csv", out_dir / "results.md"
    cols = sorted({k for r in rows for k in r}, key=lambda k: (k not in ("scenario", "planner", "seed"), k))
    tmp = csv_path.with_name(".results.csv.tmp")
    with tmp.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=cols)
        w.writeheader()
        w.writerows(rows)
    os.replace(tmp, csv_path)
    agg = aggregate(rows)

    def pm(v, digits=2):
        m, s = v
        return "–" if m is None else f"{m:.{digits}f} ± {s:.{digits}f}"

    lines = [
        f"# {title}",
        "",
        "Mean ± std over seeds. success = no physics contact and every goal reached (MuJoCo).",
        "",
        *_machine_lines(rows),
        "| scenario | planner | seeds | success | contacts | planned min dist (m) | executed min dist (m) "
        "| length max / mean / min (m) | makespan (s) | plan time (s) | sim × real time |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]

    def cell(text) -> str:  # a '|' in a file name or a label split the row into extra columns
        return str(text).replace("|", "\\|")

    for a in agg:
        lines.append(
            f"| {cell(a['scenario'])} | {cell(a['planner'])} | {a['seeds']}"
            + (f" ({a['errors']} errors)" if a["errors"] else "")
            + f" | {100 * a['success_rate']:.0f} % | {pm(a['contacts'], 1)} | {pm(a['planned_min_dist_m'], 3)} "
            f"| {pm(a['executed_min_dist_m'], 3)} | {pm(a['length_max_m'])} / {pm(a['length_mean_m'])} / "
            f"{pm(a['length_min_m'])} | {pm(a['makespan_s'], 1)} | {pm(a['plan_wall_s'])} | {pm(a['sim_rtf'], 0)} |"
        )
    tmp = md_path.with_name(".results.md.tmp")
    tmp.write_text("\n".join(lines) + "\n")
    os.replace(tmp, md_path)
    return csv_path, md_path


def _machine_lines(rows: list[dict]) -> list[str]:
    """Which machines computed the cells (plan times are only comparable on one machine)."""
    counts: dict[str, int] = {}
    for r in rows:
        if r.get("machine"):
            counts[r["machine"]] = counts.get(r["machine"], 0) + 1
    if not counts:
        return []
    return ["Computed on: " + "; ".join(f"{m}: {n} cells" for m, n in sorted(counts.items())) + ".", ""]


def write_plots(rows: list[dict], out_dir: Path) -> list[Path]:
    """success / mean length / plan time vs number of robots, one line per planner (swap-N scenarios)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    agg = [a for a in aggregate(rows) if re.match(r"^swap-\d+$", a["scenario"])]
    if not agg:
        return []
    planners = sorted({a["planner"] for a in agg})
    paths = []
    for key, label, fname in (
        ("success_rate", "success rate (MuJoCo)", "success_vs_n.png"),
        ("length_mean_m", "mean path length (m)", "length_vs_n.png"),
        ("plan_wall_s", "plan wall time (s)", "plan_time_vs_n.png"),
    ):
        fig, ax = plt.subplots(figsize=(5, 3.5))
        for p in planners:
            pts = sorted(
                (int(a["scenario"].split("-")[1]), a[key] if key == "success_rate" else a[key][0])
                for a in agg
                if a["planner"] == p and (key == "success_rate" or a[key][0] is not None)
            )
            if pts:
                ax.plot(*zip(*pts), "o-", label=p.replace("$", r"\$"))  # a name is data, not mathtext
        ax.set_xlabel("robots (swap-N)")
        ax.set_ylabel(label)
        if key == "plan_wall_s":
            ax.set_yscale("log")
        ax.legend(fontsize=7)
        fig.tight_layout()
        path = out_dir / fname
        fig.savefig(path, dpi=80)
        plt.close(fig)
        paths.append(path)
    return paths
