"""Would a planner whose waypoint spacing follows what the robot can do time faster? (issue #15, part 3)

    python scripts/bench/spacing_whatif.py --seeds 0-2

Takes diffusion plans as sampled and re-spaces each robot's waypoints along its OWN path (same path,
same plan time) so that its speed varies smoothly: the segment lengths are averaged over a window of w
waypoints (w = 1: the plan as sampled; large w: constant speed). Then times both with the team timing
and reports the makespan / lower bound and whether the proof (clearance ≥ plan minimum − 5 cm, limits)
still holds, i.e. whether the re-spacing kept the coordination. No planner is changed.
"""

from __future__ import annotations

import argparse
import os
import sys

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402


def respace(positions: np.ndarray, window: int) -> np.ndarray:
    """Each robot's waypoints moved along its own polyline so its segment lengths are their moving
    average over `window` waypoints (the total length and the end points stay)."""
    if window <= 1:
        return positions
    out = np.empty_like(positions)
    for i, path in enumerate(positions):
        seg = np.linalg.norm(np.diff(path, axis=0), axis=-1)
        cum = np.r_[0.0, np.cumsum(seg)]
        kernel = np.ones(window) / window
        smooth = np.convolve(np.pad(seg, window // 2, mode="edge"), kernel, mode="valid")[: len(seg)]
        target = np.r_[0.0, np.cumsum(smooth)] * (cum[-1] / max(smooth.sum(), 1e-12))
        keep = np.r_[True, np.diff(cum) > 1e-12]
        out[i] = np.stack([np.interp(target, cum[keep], path[keep, d]) for d in (0, 1)], -1)
    return out


def main(argv=None) -> int:
    from simplan import pipeline
    from simplan.loaders import load_scenario
    from simplan.plan import Plan, min_pairwise_distance
    from simplan.timing import time_plan

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="0-2")
    ap.add_argument("--scenarios", default="swap-8,swap-10,obstacle-swap-4")
    ap.add_argument("--windows", default="1,5,11,61")
    args = ap.parse_args(argv)
    a, b = (int(x) for x in args.seeds.split("-"))
    windows = [int(w) for w in args.windows.split(",")]
    print("| scenario | seed | " + " | ".join(f"w={w}: ratio, proof, min dist" for w in windows) + " |")
    print("|---|---|" + "---|" * len(windows))
    for name in args.scenarios.split(","):
        sc = load_scenario(name)
        for seed in range(a, b + 1):
            plan, _ = pipeline.make_plan(sc, "diffusion", seed=seed)
            cells = []
            for w in windows:
                p = Plan(respace(plan.positions, w), plan.dt)
                ref = time_plan(p, sc.limits, timing="team")
                proof = prove_against(ref, plan, min_pairwise_distance)
                cells.append(
                    f"{ref.info['makespan_over_lower_bound']:.2f}, {'ok' if proof[0] else 'FAILS'}, {proof[1]:.2f}"
                )
            print(f"| {name} | {seed} | " + " | ".join(cells) + " |", flush=True)
    return 0


def prove_against(ref, original, min_pairwise_distance):
    """The re-spaced reference against the ORIGINAL plan's clearance (the coordination it had)."""
    from simplan.timing.proof import DISTANCE_TOLERANCE_M, INTERACTION_M, swept_min_distance

    need = min(min_pairwise_distance(original.positions)[0], INTERACTION_M) - DISTANCE_TOLERANCE_M
    d = swept_min_distance(ref.positions)
    return ref.info["proof"]["ok"] and d >= need, d


if __name__ == "__main__":
    sys.exit(main())
