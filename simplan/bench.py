"""`simplan bench`: scenarios × planners × seeds through the same pipeline and physics → one table.

Each cell (scenario, planner variant, seed) runs plan → time → execute in a worker process and saves its
full report as `cells/<key>.json`; finished cells are kept, so an interrupted bench resumes where it
stopped. A planner that raises or runs past the time limit is recorded as a failed cell and the bench
goes on. The table (CSV + markdown) and the plots are recomputed from the saved cell reports.
"""

from __future__ import annotations

import json
import math
import os
import re
import signal
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from simplan.errors import UserError
from simplan.pipeline import json_default


@dataclass(frozen=True)
class Variant:
    """A planner with fixed options, under a label (e.g. diffusion with prior uniform-sparse:30)."""

    planner: str
    options: dict = field(default_factory=dict)
    label: str | None = None

    @property
    def name(self) -> str:
        if self.label:
            return self.label
        opts = ",".join(f"{k}={v}" for k, v in sorted(self.options.items()))
        return f"{self.planner}[{opts}]" if opts else self.planner

    @staticmethod
    def parse(text: str) -> Variant:
        """'diffusion', 'diffusion:prior=uniform-sparse:6,steps=50' or 'orca-bias=orca:bias=0.3'."""
        label = None
        if "=" in text.split(":", 1)[0]:
            label, text = text.split("=", 1)
        planner, _, rest = text.partition(":")
        options = {}
        for item in filter(None, re.split(r",(?=[a-z_]+=)", rest)):
            key, sep, value = item.partition("=")
            if not sep:
                raise UserError(f"planner variant '{text}': options are key=value, got '{item}'")
            options[key] = int(value) if value.lstrip("-").isdigit() else value
        return Variant(planner, options, label)


def parse_seeds(text: str) -> list[int]:
    """'0-9' or '0,3,5'."""
    try:
        if "-" in text:
            a, b = text.split("-", 1)
            return list(range(int(a), int(b) + 1))
        return [int(x) for x in text.split(",")]
    except ValueError:
        raise UserError(f"--seeds {text!r}: expected A-B or a comma list of integers") from None


def cell_key(scenario: str, variant: Variant, seed: int) -> str:
    raw = f"{scenario}__{variant.name}__seed{seed}"
    return re.sub(r"[^A-Za-z0-9_.=+-]+", "_", raw)


class _Timeout(Exception):
    pass


def _alarm(signum, frame):
    raise _Timeout()


_WARMED: set[str] = set()  # variants this worker process has already planned once


def run_cell(scenario_spec: str, variant: Variant, seed: int, timeout_s: float) -> dict:
    """Worker: one full pipeline run; never raises (failures become the cell's `error`).

    Plan times are steady-state: the first cell of each variant in a worker process is planned once
    untimed first (torch's one-time start-up, ~1 s, would otherwise land on whichever cell came first;
    planners are deterministic, so the timed plan is the same plan)."""
    import torch

    torch.set_num_threads(1)  # one process per core; torch's pool spin-waits when cores are shared
    from simplan import pipeline
    from simplan.outcome import build_report
    from simplan.scenario import load_scenario

    t0 = time.perf_counter()
    old = signal.signal(signal.SIGALRM, _alarm)
    signal.setitimer(signal.ITIMER_REAL, timeout_s)
    try:
        scenario = load_scenario(scenario_spec)
        if variant.name not in _WARMED:
            pipeline.make_plan(scenario, variant.planner, seed=seed, **variant.options)
            _WARMED.add(variant.name)
        plan, wall = pipeline.make_plan(scenario, variant.planner, seed=seed, **variant.options)
        stages = pipeline.execute_plan(scenario, plan)
        report = build_report(scenario, variant.name, seed, plan=plan, plan_wall_s=wall, **stages)
        report["error"] = None
    except _Timeout:
        report = {"error": f"timed out after {timeout_s:.0f} s"}
    except Exception as e:  # a planner bug must not lose the other cells
        report = {"error": f"{type(e).__name__}: {str(e).splitlines()[0] if str(e) else ''}"}
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)
    report.update(
        scenario=scenario_spec, planner=variant.name, seed=seed, cell_seconds=time.perf_counter() - t0
    )
    return report


def row_from_report(rep: dict) -> dict:
    """One flat table row, recomputed from a saved cell report."""
    row = {
        "scenario": rep["scenario"],
        "planner": rep["planner"],
        "seed": rep["seed"],
        "error": rep.get("error"),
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


def run_bench(
    scenarios: list[str],
    variants: list[Variant],
    seeds: list[int],
    out_dir: Path,
    workers: int = 2,
    timeout_s: float = 600.0,
    progress: bool = True,
) -> list[dict]:
    """Run every missing cell, then return all rows (finished cells from earlier runs included)."""
    from simplan.scenario import load_scenario

    for s in scenarios:
        load_scenario(s)  # bad names fail before any work starts
    cells_dir = out_dir / "cells"
    cells_dir.mkdir(parents=True, exist_ok=True)
    todo = [
        (s, v, seed)
        for s in scenarios
        for v in variants
        for seed in seeds
        if not (cells_dir / f"{cell_key(s, v, seed)}.json").exists()
    ]
    if todo:
        from tqdm.auto import tqdm

        bar = tqdm(total=len(todo), desc="bench cells", unit="cell", disable=not progress)
        with ProcessPoolExecutor(max_workers=max(1, workers)) as pool:
            futures = {pool.submit(run_cell, s, v, seed, timeout_s): (s, v, seed) for s, v, seed in todo}
            for fut in as_completed(futures):
                s, v, seed = futures[fut]
                rep = fut.result()
                path = cells_dir / f"{cell_key(s, v, seed)}.json"
                tmp = path.with_suffix(".tmp")
                tmp.write_text(json.dumps(rep, indent=1, default=json_default))
                os.replace(tmp, path)  # a killed bench never leaves a half-written cell
                bar.update(1)
        bar.close()
    rows = []
    for s in scenarios:
        for v in variants:
            for seed in seeds:
                rep = json.loads((cells_dir / f"{cell_key(s, v, seed)}.json").read_text())
                rows.append(row_from_report(rep))
    return rows


# ---------------------------------------------------------------- tables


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
    with csv_path.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=cols)
        w.writeheader()
        w.writerows(rows)
    agg = aggregate(rows)

    def pm(v, digits=2):
        m, s = v
        return "–" if m is None else f"{m:.{digits}f} ± {s:.{digits}f}"

    lines = [
        f"# {title}",
        "",
        "Mean ± std over seeds. success = no physics contact and every goal reached (MuJoCo).",
        "",
        "| scenario | planner | seeds | success | contacts | planned min dist (m) | executed min dist (m) "
        "| length max / mean / min (m) | makespan (s) | plan time (s) | sim × real time |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for a in agg:
        lines.append(
            f"| {a['scenario']} | {a['planner']} | {a['seeds']}"
            + (f" ({a['errors']} errors)" if a["errors"] else "")
            + f" | {100 * a['success_rate']:.0f} % | {pm(a['contacts'], 1)} | {pm(a['planned_min_dist_m'], 3)} "
            f"| {pm(a['executed_min_dist_m'], 3)} | {pm(a['length_max_m'])} / {pm(a['length_mean_m'])} / "
            f"{pm(a['length_min_m'])} | {pm(a['makespan_s'], 1)} | {pm(a['plan_wall_s'])} | {pm(a['sim_rtf'], 0)} |"
        )
    md_path.write_text("\n".join(lines) + "\n")
    return csv_path, md_path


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
                ax.plot(*zip(*pts), "o-", label=p)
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
