"""How plan time and memory grow with N (swap-4 … swap-32) for each planner; where the diffusion time goes.

    python scripts/bench/scaling.py [--ns 4,8,16,32] [--out docs/scaling.md]

Each (planner, N) runs in a fresh process (one torch thread): wall time is the median of --repeats plans,
memory is that process's peak RSS growth over its state after imports (VmHWM − VmRSS before planning).
The diffusion planner is then profiled with cProfile on swap-10 to split network, cost gradient and the rest.
"""

from __future__ import annotations

import argparse
import cProfile
import multiprocessing as mp
import platform
import pstats
import time
from pathlib import Path

from simplan.startup import apply_thread_policy, start


def _status_kb(field: str) -> int:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith(field + ":"):
            return int(line.split()[1])
    return 0


def _measure(args) -> dict:
    planner_name, n, repeats = args
    apply_thread_policy()  # a fresh process per measurement
    from simplan.registry import make_planner
    from simplan.scenario import builtin

    scenario = builtin(f"swap-{n}")
    planner = make_planner(planner_name)
    planner.plan(builtin("swap-2"), seed=0)  # warm-up: lazy imports, allocator
    rss0 = _status_kb("VmRSS")
    times = []
    for seed in range(repeats):
        t0 = time.perf_counter()
        planner.plan(scenario, seed=seed)
        times.append(time.perf_counter() - t0)
    times.sort()
    return {
        "planner": planner_name,
        "n": n,
        "seconds": times[len(times) // 2],
        "peak_mb": (_status_kb("VmHWM") - rss0) / 1024,
    }


def profile_diffusion(n: int = 10) -> str:
    apply_thread_policy()  # a fresh process per measurement
    from planners.diffusion.planner import DiffusionPlanner
    from simplan.scenario import builtin

    planner = DiffusionPlanner()
    scenario = builtin(f"swap-{n}")
    planner.plan(scenario, seed=0)
    prof = cProfile.Profile()
    prof.enable()
    plan = planner.plan(scenario, seed=1)
    prof.disable()
    stats = pstats.Stats(prof)
    total = plan.info["sampling_wall_seconds"]
    net = plan.info["network_seconds"]

    def cum(funcname: str, file_part: str) -> float:
        return sum(v[3] for k, v in stats.stats.items() if k[2] == funcname and file_part in k[0])

    guidance = cum("_guidance_step", "guided.py")  # cost forward + backward in the reverse steps
    refine = cum("refine", "refine.py")  # the L-BFGS refine of the final sample
    lines = [
        f"Profile of one `diffusion` (preset default) plan of swap-{n}: sampler {total:.3f} s, of which U-Net "
        f"forward {net:.3f} s ({100 * net / total:.0f} %), cost-gradient guidance steps {guidance:.3f} s "
        f"({100 * guidance / total:.0f} %), the L-BFGS refine {refine:.3f} s ({100 * refine / total:.0f} %), "
        f"the rest (blends, posterior, bookkeeping) {max(total - net - guidance - refine, 0):.3f} s.",
        "",
        "Top functions by cumulative time:",
        "",
        "```",
    ]
    import io

    buf = io.StringIO()
    pstats.Stats(prof, stream=buf).sort_stats("cumulative").print_stats(12)
    lines += [ln for ln in buf.getvalue().splitlines() if ln.strip()][-14:]
    lines.append("```")
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ns", default="4,8,16,32")
    ap.add_argument("--planners", default="straight,orca-bias,cost-only,diffusion")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--out", default="docs/scaling.md")
    args = ap.parse_args()
    start()
    ns = [int(n) for n in args.ns.split(",")]
    planners = args.planners.split(",")
    jobs = [(p, n, args.repeats) for p in planners for n in ns]
    ctx = mp.get_context("spawn")
    with ctx.Pool(1, maxtasksperchild=1) as pool:
        rows = pool.map(_measure, jobs, chunksize=1)
    lines = [
        "# Scaling with the number of robots",
        "",
        f"swap-N, median of {args.repeats} plans, one torch thread; {platform.machine()}, 2 cores shared.",
        "",
        "| planner | " + " | ".join(f"N={n}: time (s) / peak +MB" for n in ns) + " |",
        "|---|" + "---|" * len(ns),
    ]
    for p in planners:
        cells = [next(r for r in rows if r["planner"] == p and r["n"] == n) for n in ns]
        lines.append(
            f"| {p} | " + " | ".join(f"{c['seconds']:.3f} / {c['peak_mb']:.0f}" for c in cells) + " |"
        )
    if "diffusion" in planners:
        with ctx.Pool(1) as pool:
            lines += ["", pool.apply(profile_diffusion, (10,))]
    Path(args.out).write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
