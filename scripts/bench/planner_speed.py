"""Plan time vs DDIM steps on swap-10 (and success in MuJoCo) — picks the `fast` preset's step count.

    python scripts/bench/planner_speed.py --seeds 0-4 --out docs/speed

Each cell is a full pipeline run kept under OUT/cells (resumable); prints and writes OUT/results.md.
"""

from __future__ import annotations

import argparse
import platform
from pathlib import Path

from simplan.bench import Variant, parse_seeds, run_bench, write_tables
from simplan.startup import start


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default="swap-10")
    ap.add_argument("--seeds", default="0-4")
    ap.add_argument("--steps", default="300,100,50,25")
    ap.add_argument("--out", default="docs/speed")
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    start()
    variants = [Variant("diffusion", {"preset": "paper"}, "paper-300")]
    variants += [Variant("diffusion", {"steps": int(n)}, f"default-{n}") for n in args.steps.split(",")]
    variants += [Variant("diffusion", {"preset": "fast"}, "fast")]
    out = Path(args.out)
    rows = run_bench([args.scenario], variants, parse_seeds(args.seeds), out, workers=args.workers)
    _, md = write_tables(rows, out, title=f"Plan time vs DDIM steps — {args.scenario}")
    with md.open("a") as f:
        f.write(
            f"\nMachine: {platform.processor() or platform.machine()}, {platform.system()}, 1 torch thread per worker.\n"
        )
    print(md.read_text())


if __name__ == "__main__":
    main()
