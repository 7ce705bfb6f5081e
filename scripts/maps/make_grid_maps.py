"""Random MovingAI grid maps no session tuned on: scattered blocks and rooms with a door in every wall.

    python scripts/maps/make_grid_maps.py --seed 5000 --count 6 --out runs/grid_maps
    simplan bench --scenarios "runs/grid_maps/gen0-blocks-32.map@runs/grid_maps/gen0-blocks-32.scen:8,…" \\
                  --planners "diffusion;grid-prioritized;orca-bias" --seeds 0

Even-numbered maps are blocks (each cell blocked with a probability of 8–18 %), odd ones rooms (walls every 6
or 8 cells, one door per wall segment); sides of 24, 32 or 40 cells. Each .scen holds `--agents` tasks with
starts and goals drawn from the largest free component, all distinct (docs/mapf.md, *Big maps*).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from scipy.ndimage import label


def make_map(rng: np.random.Generator, rooms: bool) -> np.ndarray:
    """(h, w) bools, True = blocked."""
    h = w = int(rng.choice([24, 32, 40]))
    if not rooms:
        return rng.random((h, w)) < rng.uniform(0.08, 0.18)
    g = np.zeros((h, w), bool)
    step = int(rng.choice([6, 8]))
    g[::step, :] = True
    g[:, ::step] = True
    for y in range(0, h, step):
        for x in range(0, w, step):  # a door in the wall segment right of and below each corner
            g[y, min(x + int(rng.integers(1, step)), w - 1)] = False
            g[min(y + int(rng.integers(1, step)), h - 1), x] = False
    return g


def tasks(rng: np.random.Generator, blocked: np.ndarray, agents: int) -> np.ndarray:
    """(agents, 2, 2) (start, goal) cells as (x, y), all distinct, in the largest free component."""
    lab, _ = label(~blocked)
    big = np.bincount(lab[~blocked]).argmax()
    free = np.argwhere(lab == big)[:, ::-1]  # (x, y)
    if len(free) < 2 * agents:
        raise SystemExit(f"a map has {len(free)} free cells, fewer than 2 × {agents}")
    pick = free[rng.choice(len(free), 2 * agents, replace=False)]
    return np.stack([pick[:agents], pick[agents:]], axis=1)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seed", type=int, default=5000)
    ap.add_argument("--count", type=int, default=6)
    ap.add_argument("--agents", type=int, default=8)
    ap.add_argument("--out", type=Path, default=Path("runs/grid_maps"))
    args = ap.parse_args(argv)
    rng = np.random.default_rng(args.seed)
    args.out.mkdir(parents=True, exist_ok=True)
    for k in range(args.count):
        rooms = k % 2 == 1
        g = make_map(rng, rooms)
        h, w = g.shape
        name = f"gen{k}-{'rooms' if rooms else 'blocks'}-{h}"
        rows = "\n".join("".join("@" if c else "." for c in row) for row in g)
        (args.out / f"{name}.map").write_text(f"type octile\nheight {h}\nwidth {w}\nmap\n{rows}\n")
        lines = [f"0\t{name}.map\t{w}\t{h}\t{s[0]}\t{s[1]}\t{e[0]}\t{e[1]}\t0" for s, e in tasks(rng, g, args.agents)]
        (args.out / f"{name}.scen").write_text("version 1\n" + "\n".join(lines) + "\n")
        print(args.out / f"{name}.map")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
