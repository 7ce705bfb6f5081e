"""Cost and result of the timing itself, this checkout against a baseline commit, side by side (issue #15).

    python scripts/bench/timing_speed.py                      # against main
    python scripts/bench/timing_speed.py --baseline 92420fb --rounds 3
    python scripts/bench/timing_speed.py --plan-set crowd --timings robots --rounds 1   # the crowd maps
    python scripts/bench/timing_speed.py --plan-set crowd --add-plans runs/e-blocks-100.diffusion.npz

The plans (diffusion swap-4..10 seeds 0-4, orca-bias swaps, obstacle-swap-4 and the fields for every
planner, straight swap-10 / swap-100) are made once and cached (`--plans`, an .npz), so both versions
time the very same plans. The baseline's `simplan/` is extracted with `git archive` into a temporary
folder and run in its own process; the two versions alternate round by round (`--rounds`), each
round timing every plan once, so a load change on the shared machine hits both alike. Cost: CPU
seconds (time.process_time) of `time_plan`, best over the rounds, ruckig's piece cache cleared before
every call (a warm cache would flatter repeated calls). Also compared: makespan, which timing was used,
whether the proof held, the fallback and the samples themselves (sha1 of t, p, v, a; where those
differ, the largest difference of positions, velocities and accelerations).

`--plan-set crowd`: the crowd maps instead (CROWDS, planned with `--crowd-planners`, seed 0; their own
cache unless `--plans` names one, runs/timing_speed/crowd_plans.npz), and any plan files
`--add-plans` names (`simplan plan -o` files named <scenario>.<planner>.npz, the scenario in
scripts/maps/scenarios/): 100-robot plans cost seconds a call.

`--plan-set heldout`: maps no session tuned on (make_heldout_plans: 49 generated files, orca-bias and
prioritized-astar, 98 plans; runs/timing_speed/heldout_plans.npz); `--heldout-offset 3000 --no-unseen`: the
thirteenth session's second such set (41 files, 82 plans; runs/timing_speed/heldout3000_plans.npz).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

ROOT = Path(__file__).resolve().parents[2]
sys.path.append(str(ROOT))  # (run as a script: scripts.bench.baseline from the checkout, after PYTHONPATH)
from scripts.bench.baseline import baseline_source, run_worker, samples_sha1  # noqa: E402

SWAPS = ["swap-4", "swap-6", "swap-8", "swap-10"]
OTHERS = ["obstacle-swap-4", "field-6-s0", "field-8-s2", "field-8-s3"]
MAPS = "scripts/maps/scenarios"
CROWDS = ["e-blocks-36", "e-blocks-64", "e-blocks-100"]


def plan_cells(out: dict, cells) -> dict:
    """out with every (scenario, planner, seed) cell planned and keyed 'scenario|planner|seed|dt' (the
    cache's keys), skipping cells that out already holds."""
    from simplan import pipeline
    from simplan.loaders import load_scenario

    for sc, pl, seed in cells:
        if not any(k.startswith(f"{sc}|{pl}|{seed}|") for k in out):
            plan, _ = pipeline.make_plan(load_scenario(sc), pl, seed=seed)
            out[f"{sc}|{pl}|{seed}|{plan.dt}"] = plan.positions
            print("planned", sc, pl, seed, flush=True)
    return out


def save_plans(path: Path, out: dict) -> None:
    import numpy as np

    path.parent.mkdir(parents=True, exist_ok=True)
    np.savez(path, **out)


def make_plans(path: Path, seeds: range) -> None:
    """The plan set, cached as positions keyed 'scenario|planner|seed|dt'."""
    from planners.straight import StraightPlanner
    from simplan.loaders import load_scenario

    cells = [(sc, "diffusion", s) for sc in SWAPS for s in seeds] + [(sc, "orca-bias", 0) for sc in SWAPS]
    cells += [(sc, pl, 0) for sc in OTHERS for pl in ("diffusion", "orca-bias", "prioritized-astar")]
    out = plan_cells({}, cells)
    for sc in ("swap-10", "swap-100"):
        plan = StraightPlanner().plan(load_scenario(sc))
        out[f"{sc}|straight|0|{plan.dt}"] = plan.positions
    save_plans(path, out)


def make_map_plans(path: Path) -> None:
    """The map benchmark's plan set: every scenario file of scripts/maps/scenarios planned once (seed 0)
    with each of diffusion, prioritized-astar and orca-bias; the same cache keys as make_plans."""
    specs = sorted(str(f.relative_to(ROOT)) for f in (ROOT / MAPS).glob("*.yaml"))
    save_plans(
        path,
        plan_cells(
            {}, [(sc, pl, 0) for sc in specs for pl in ("diffusion", "prioritized-astar", "orca-bias")]
        ),
    )


HELDOUT_OFFSET = 1000  # the twelfth session's held-out set: its files and cache keep their first names


def heldout_tag(offset: int) -> str:
    """What names a held-out set's map folder and cache: '' for HELDOUT_OFFSET, else the offset."""
    return "" if offset == HELDOUT_OFFSET else str(offset)


def make_heldout_plans(path: Path, offset: int = HELDOUT_OFFSET, unseen: bool = True) -> None:
    """A held-out plan set (twelfth session): the map benchmark's families drawn from other seeds (the
    41 files of ≤ 16 robots of `make_map_bench.py --seed-offset <offset> --max-robots 16`) and, with
    `unseen`, the 8 files of families the benchmark lacks (`make_unseen_families.py`), written next to the
    cache, each planned once (seed 0) by orca-bias and prioritized-astar; the same cache keys as
    make_plans. The thirteenth session's second set: offset 3000, without the unseen families."""
    files = path.parent / "_".join(filter(None, ("heldout_maps", heldout_tag(offset))))
    env = dict(os.environ, PYTHONPATH=f"{ROOT}{os.pathsep}{os.environ.get('PYTHONPATH', '')}")
    makers = [("make_map_bench", ["--seed-offset", str(offset), "--max-robots", "16"])]
    for module, extra in makers + ([("make_unseen_families", [])] if unseen else []):
        cmd = [sys.executable, "-m", f"scripts.maps.{module}", *extra, "--out", str(files)]
        subprocess.run(cmd, cwd=ROOT, env=env, check=True)
    specs = sorted(str(f) for f in files.glob("*.yaml"))
    save_plans(
        path, plan_cells({}, [(sc, pl, 0) for sc in specs for pl in ("orca-bias", "prioritized-astar")])
    )


def make_crowd_plans(path: Path, planners: list[str], files: list[str]) -> None:
    """The crowd plan set, keyed as make_plans' (the scenario as its file): CROWDS × planners, seed
    0, and the plan files given (named <scenario>.<planner>.npz); added to the cache if it exists."""
    import numpy as np

    from simplan.errors import UserError
    from simplan.plan import load_plan

    out = dict(np.load(path)) if path.exists() else {}
    for f in files:
        name = Path(f).name.removesuffix(".npz")
        if "." not in name:
            raise UserError(f"plan file {f}: name it <scenario>.<planner>.npz")
        sc, pl = name.rsplit(".", 1)
        plan = load_plan(f)
        out[f"{MAPS}/{sc}.yaml|{pl}|file|{plan.dt}"] = plan.positions
    cells = [(f"{MAPS}/{sc}.yaml", pl, 0) for sc in CROWDS for pl in planners]
    # a (scenario, planner) with a plan file or a cached plan of any seed is not planned again
    save_plans(
        path, plan_cells(out, [c for c in cells if not any(k.startswith(f"{c[0]}|{c[1]}|") for k in out)])
    )


def worker(plans_path: str, timings: list[str], only: str = "", dump: str = "") -> list[dict]:
    """Time every cached plan once with each timing (run inside the version under test); dump: a
    folder for each result's samples (row index .npz), to compare samples that are not bitwise equal."""
    import numpy as np

    from simplan.loaders import load_scenario
    from simplan.plan import Plan
    from simplan.timing import phase, time_plan

    z = np.load(plans_path)
    # (versions before clear_piece_cache existed: the same cache, reached by name)
    clear = getattr(phase, "clear_piece_cache", None) or vars(phase)["_solved_rows"].cache_clear
    rows = []
    for key in z.files:
        if only and not any(x in key for x in only.split(",")):
            continue
        sc, pl, seed, dt = key.split("|")
        plan = Plan(positions=z[key], dt=float(dt))
        limits = load_scenario(sc).limits
        for timing in timings:
            clear()
            c = time.process_time()
            ref = time_plan(plan, limits, timing=timing)
            cpu = time.process_time() - c
            proof = ref.info["proof"]
            if dump:
                np.savez(Path(dump) / f"{len(rows)}.npz", t=ref.t, p=ref.positions, v=ref.velocities,
                         a=ref.accelerations)  # fmt: skip
            rows.append(
                {
                    "plan": f"{Path(sc).stem} {pl} {seed}",
                    "robots": plan.n_robots,
                    "timing": timing,
                    "cpu_s": cpu,
                    "used": ref.method,
                    "makespan_s": float(ref.finish_times().max()),
                    "ratio": ref.info["makespan_over_lower_bound"],
                    "proof_ok": proof["ok"],
                    "min_distance_m": proof["min_distance_m"],
                    "fallback": ref.info["fallback"],
                    "samples_sha1": samples_sha1(ref),
                }
            )
    return rows


def run_version(src: Path, plans: Path, timings: list[str], only: str, dump: str = "") -> list[dict]:
    argv = [__file__, "--worker", "--plans", str(plans), "--timings", ",".join(timings), "--only", only]
    return run_worker(src, argv + ["--dump", dump])


RESULT_KEYS = ("used", "makespan_s", "ratio", "proof_ok", "min_distance_m", "fallback", "samples_sha1")


def summarise(base: list[list[dict]], new: list[list[dict]]) -> list[dict]:
    """Best CPU over the rounds per (plan, timing), the results of the first round."""
    table = []
    for i, b0 in enumerate(base[0]):
        n0 = new[0][i]
        assert (b0["plan"], b0["timing"]) == (n0["plan"], n0["timing"])
        table.append(
            {
                **{k: b0[k] for k in ("plan", "robots", "timing")},
                "base_cpu": min(r[i]["cpu_s"] for r in base),
                "new_cpu": min(r[i]["cpu_s"] for r in new),
                "base": {k: b0.get(k) for k in RESULT_KEYS},
                "new": {k: n0.get(k) for k in RESULT_KEYS},
            }
        )
    return table


def sample_differences(table: list[dict], base_dir: Path, new_dir: Path) -> None:
    """Largest |difference| of positions, velocities, accelerations (m, m/s, m/s²) where the two
    versions' samples are not bitwise equal (row["samples_max_diff"]; None: different lengths)."""
    import numpy as np

    for i, row in enumerate(table):
        if row["base"]["samples_sha1"] == row["new"]["samples_sha1"]:
            continue
        b, n = np.load(base_dir / f"{i}.npz"), np.load(new_dir / f"{i}.npz")
        same_shape = all(b[k].shape == n[k].shape for k in "tpva")
        row["samples_max_diff"] = [float(np.abs(b[k] - n[k]).max()) for k in "pva"] if same_shape else None


def markdown(table: list[dict], baseline: str) -> str:
    lines = [
        f"| plan | timing | CPU s {baseline} | CPU s now | now / {baseline} | makespan s {baseline} → now "
        "| used | proof |",
        "|---|---|---|---|---|---|---|---|",
    ]
    same = sum(r["base"] == r["new"] for r in table)
    for r in table:
        b, n = r["base"], r["new"]
        used = b["used"] if b["used"] == n["used"] else f"{b['used']} → {n['used']}"
        proof = "ok" if b["proof_ok"] and n["proof_ok"] else f"{b['proof_ok']} → {n['proof_ok']}"
        lines.append(
            f"| {r['plan']} | {r['timing']} | {r['base_cpu']:.3f} | {r['new_cpu']:.3f} "
            f"| {r['new_cpu'] / r['base_cpu']:.2f} | {b['makespan_s']:.2f} → {n['makespan_s']:.2f} "
            f"| {used} | {proof} |"
        )
    lines.append(
        f"\nSame result (timing used, makespan, proof, minimum distance, fallback, sha1 of t/p/v/a) "
        f"on {same} of {len(table)} rows."
    )
    for r in table:
        if "samples_max_diff" in r:
            d = r["samples_max_diff"]
            what = (
                "different lengths" if d is None else "at most {:.1e} m, {:.1e} m/s, {:.1e} m/s²".format(*d)
            )
            lines.append(f"- {r['plan']} {r['timing']}: samples not bitwise equal, {what}")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--baseline", default="main", help="git commit or branch to compare against")
    ap.add_argument("--plans", default="", help="plan cache (made if missing)")
    ap.add_argument("--seeds", default="0-4", help="diffusion seeds on the swaps (when making the cache)")
    ap.add_argument("--plan-set", choices=("suite", "maps", "crowd", "heldout"), default="suite",
                    help="when making the cache: the suite's plans, or every map file with each planner; "
                         "crowd: the crowd maps; heldout: held-out map files (module docstring)")  # fmt: skip
    ap.add_argument("--heldout-offset", type=int, default=HELDOUT_OFFSET, help="heldout set: make_map_bench's --seed-offset")
    ap.add_argument("--no-unseen", action="store_true", help="heldout set: without make_unseen_families' files")
    ap.add_argument("--crowd-planners", default="prioritized-astar", help="the crowd set's planners (commas)")
    ap.add_argument("--add-plans", default="", help="crowd set: plan files <scenario>.<planner>.npz (commas)")
    ap.add_argument("--timings", default="team,robots")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--out", default="runs/timing_speed/result.json")
    ap.add_argument("--only", default="", help="only plans whose key contains one of these (commas)")
    ap.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--dump", default="", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    timings = args.timings.split(",")
    if args.worker:
        import simplan

        rows = worker(args.plans, timings, args.only, args.dump)
        print(json.dumps({"src": simplan.__file__, "rows": rows}))
        return 0
    crowd = args.plan_set == "crowd"
    # each set its own cache by default (the suite's keeps its old name)
    name = {"suite": "", "heldout": f"heldout{heldout_tag(args.heldout_offset)}_"}
    plans = Path(args.plans or f"runs/timing_speed/{name.get(args.plan_set, args.plan_set + '_')}plans.npz")
    if crowd:
        from simplan.errors import UserError

        try:
            files = [f for f in args.add_plans.split(",") if f]
            make_crowd_plans(plans, args.crowd_planners.split(","), files)
        except UserError as e:
            print(f"timing_speed: {e}", file=sys.stderr)
            return 2
    elif not plans.exists() and args.plan_set == "maps":
        make_map_plans(plans)
    elif not plans.exists() and args.plan_set == "heldout":
        make_heldout_plans(plans, args.heldout_offset, not args.no_unseen)
    elif not plans.exists():
        a, b = (int(x) for x in args.seeds.split("-"))
        make_plans(plans, range(a, b + 1))
    base, new = [], []
    with baseline_source(args.baseline) as src, tempfile.TemporaryDirectory() as tmp:
        dumps = (Path(tmp) / "base", Path(tmp) / "new")
        for d in dumps:
            d.mkdir()
        for k in range(args.rounds):  # alternate: both versions see the same machine load
            first = k == 0  # (the first round also keeps the samples, after timing each call)
            base.append(run_version(src, plans, timings, args.only, str(dumps[0]) if first else ""))
            new.append(run_version(ROOT, plans, timings, args.only, str(dumps[1]) if first else ""))
            print(f"round {k + 1}/{args.rounds} done", flush=True)
        table = summarise(base, new)
        sample_differences(table, *dumps)
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(table, indent=1))
    print(markdown(table, args.baseline))
    return 0


if __name__ == "__main__":
    sys.exit(main())
