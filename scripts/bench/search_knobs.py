"""The per-robot search's knobs against the defaults on cached plans (issue #15, twelfth session).

    python scripts/bench/search_knobs.py --plans runs/timing_speed/plans.npz,runs/timing_speed/maps_plans.npz,runs/timing_speed/heldout_plans.npz
    python scripts/bench/search_knobs.py --variants 'per25:25/800,per100:100/3200,bits3:50/1600/3' --skip e-blocks-100,e-blocks-64

Each variant sets robots.PROFILES_PER_ROBOT / PROFILES_MAX [/ scale_search.SCALE_BITS] ("defaults" = the module's own),
times every cached plan (the caches of scripts/bench/timing_speed.py, keys 'scenario|planner|seed|dt')
with the default timing in this process, and prints per variant: the plans where the search won,
how many got faster / slower than with the defaults, the geometric mean and the extremes of makespan /
the defaults', and CPU / the defaults' (variants run one after another: read CPU as a rough ratio).
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")


def parse_variants(text: str) -> dict:
    """'name:per/max[/bits],...' → {name: (per, max, bits or None)}."""
    out = {}
    for item in filter(None, text.split(",")):
        name, _, spec = item.partition(":")
        parts = [int(x) for x in spec.split("/")]
        if len(parts) not in (2, 3) or min(parts) <= 0:
            raise ValueError(f"variant {item!r}: want name:per/max[/bits] with positive integers")
        out[name] = (parts[0], parts[1], parts[2] if len(parts) == 3 else None)
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--plans", required=True, help="plan caches (commas)")
    ap.add_argument("--variants", default="per25:25/800,per100:100/3200,bits3:50/1600/3,bits4:50/1600/4,bits7:50/1600/7")
    ap.add_argument("--skip", default="", help="plans whose key contains one of these are left out (commas)")
    args = ap.parse_args(argv)
    try:
        variants = parse_variants(args.variants)
    except ValueError as e:
        print(f"search_knobs: {e}", file=sys.stderr)
        return 2
    import numpy as np

    from simplan.loaders import load_scenario
    from simplan.plan import Plan
    from simplan.timing import phase, robots, scale_search, time_plan

    plans = []
    for path in args.plans.split(","):
        if not os.path.exists(path):
            print(f"search_knobs: no plan cache {path} (make it with scripts/bench/timing_speed.py)", file=sys.stderr)
            return 2
        z = np.load(path)
        for key in z.files:
            if any(s and s in key for s in args.skip.split(",")):
                continue
            sc, _pl, _seed, dt = key.split("|")
            plans.append((key, Plan(positions=z[key], dt=float(dt)), load_scenario(sc).limits))
    defaults = (robots.PROFILES_PER_ROBOT, robots.PROFILES_MAX, scale_search.SCALE_BITS)
    results = {}
    for name, (per, top, bits) in {"defaults": defaults, **variants}.items():
        robots.PROFILES_PER_ROBOT, robots.PROFILES_MAX = per, top
        scale_search.SCALE_BITS = defaults[2] if bits is None else bits
        rows = {}
        for key, plan, limits in plans:
            phase.clear_piece_cache()
            c = time.process_time()
            ref = time_plan(plan, limits, timing="robots")
            rows[key] = (ref.method == "robots", float(ref.finish_times().max()), time.process_time() - c)
        results[name] = rows
        print(f"{name} done", file=sys.stderr, flush=True)
    robots.PROFILES_PER_ROBOT, robots.PROFILES_MAX, scale_search.SCALE_BITS = defaults
    base = results["defaults"]
    print("| variant | wins | faster / slower | geo-mean makespan / defaults' | best / worst | CPU / defaults' |")
    print("|---|---|---|---|---|---|")
    for name, rows in results.items():
        ratio = [rows[k][1] / base[k][1] for k in base]
        geo = math.exp(sum(math.log(r) for r in ratio) / len(ratio)) if ratio else 1.0
        faster, slower = sum(r < 1 - 1e-9 for r in ratio), sum(r > 1 + 1e-9 for r in ratio)
        cpu = sum(v[2] for v in rows.values()) / max(sum(v[2] for v in base.values()), 1e-12)
        print(f"| {name} | {sum(v[0] for v in rows.values())} | {faster} / {slower} | {geo:.4f} "
              f"| {min(ratio, default=1):.3f} / {max(ratio, default=1):.3f} | {cpu:.2f} |")  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
