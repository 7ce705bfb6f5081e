"""Map families that are NOT in the map benchmark's catalogue, for a generalisation check (docs/maps.md,
eleventh session): a plus-shaped crossing, a ring around a block, a zig-zag of staggered walls, a slanted
(rotated) channel, a grid of pillars. Deterministic from fixed seeds, drawn and checked like the
benchmark's layouts (make_map_bench.draw: valid starts and goals, every goal reachable).

    python -m scripts.maps.make_unseen_families [--out /tmp/unseen]   # from the repository root
    python -m scripts.maps.make_unseen_families --seed-offset 7100 --robots 16 --out /tmp/unseen-7100-16

`--seed-offset` is added to every layout's seed (new obstacles, starts and goals; 0: the files of docs/maps.md,
eleventh session); `--robots N` gives every layout N robots instead of the catalogue's count (a plus crossing
takes a multiple of 4) and names the file after it.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np
import yaml

from scripts.maps import make_map_bench
from scripts.maps.make_map_bench import WALL, both_ways, draw, enclosure, free_points, scene, wall_with_gaps
from simplan.geometry import Box, Circle


def plus(n, arm_w, seed, radius=0.3):
    """Four corner blocks leave a + of roads `arm_w` wide; a quarter of the robots at each arm's end go to
    the opposite arm (crossing traffic at the centre)."""
    L = 7.0  # arm length from the centre

    def make(rng):
        h = arm_w / 2
        obs = []
        for sx in (-1, 1):
            for sy in (-1, 1):  # four corner blocks leave a + of width arm_w
                cx, cy = sx * (h + (L - h) / 2), sy * (h + (L - h) / 2)
                obs.append(Box((cx, cy), (L - h, L - h), 0.0))
        obs += enclosure(2 * L, 2 * L)
        k = n // 4
        d = 0.4 + 1.2 + 1.0 * max(0, k - 2)  # the arm's end holds k robots: one more metre each beyond two
        ends = [
            ((L - d, -h + 0.4), (L - 0.4, h - 0.4)),
            ((-L + 0.4, -h + 0.4), (-L + d, h - 0.4)),
            ((-h + 0.4, L - d), (h - 0.4, L - 0.4)),
            ((-h + 0.4, -L + 0.4), (h - 0.4, -L + d)),
        ]
        pts = [free_points(rng, obs, k, b, radius, 2 * radius + 0.4) for b in ends]
        if any(p is None for p in pts):
            return None
        starts = np.concatenate(pts)
        goals = np.concatenate([pts[1], pts[0], pts[3], pts[2]])
        return starts, goals, obs

    return draw(make, seed, radius)


def ring(n, seed, radius=0.3, outer=12.0, inner=7.0):
    """A block in the middle of a square room: robots spread around the ring go to the opposite side."""

    def make(rng):
        obs = enclosure(outer, outer) + [Box((0.0, 0.0), (inner, inner), 0.0)]
        ang = np.sort(rng.uniform(0, 2 * np.pi, n))
        r = (outer / 2 + inner / 2) / 2

        def on_ring(angle):  # points on a square-ish ring between the block and the walls
            x = np.clip(r * 1.2 * np.cos(angle), -outer / 2 + 0.7, outer / 2 - 0.7)
            return np.stack([x, np.clip(r * 1.2 * np.sin(angle), -outer / 2 + 0.7, outer / 2 - 0.7)], -1)

        starts = on_ring(ang)
        goals = on_ring(ang + np.pi)
        return starts, goals, obs

    return draw(make, seed, radius)


def zigzag(n, gap, seed, radius=0.3):
    """Three walls with their gaps alternately at the top and the bottom (an S-shaped route), both ways."""
    w, h = 16.0, 8.0

    def make(rng):
        obs = enclosure(w, h)
        for k, x in enumerate((-3.0, 0.0, 3.0)):
            y = h / 2 - gap / 2 - 0.3 if k % 2 == 0 else -h / 2 + gap / 2 + 0.3
            obs += wall_with_gaps("y", x, -h / 2, h / 2, [(y, gap)])
        crossing = both_ways(
            rng,
            obs,
            n,
            ((-w / 2 + 0.6, -h / 2 + 0.6), (-4.0, h / 2 - 0.6)),
            ((4.0, -h / 2 + 0.6), (w / 2 - 0.6, h / 2 - 0.6)),
            radius,
        )
        return None if crossing is None else (*crossing, obs)

    return draw(make, seed, radius)


def slanted(n, width, seed, radius=0.3):
    """A channel between two walls rotated by 35° and two short blocking walls, both ways."""

    def make(rng):
        obs = enclosure(16.0, 12.0)
        a = math.radians(35)
        d = np.array([math.cos(a), math.sin(a)])
        nrm = np.array([-d[1], d[0]])
        for s in (1, -1):  # two long rotated walls forming a slanted channel through a blocking wall
            c = s * nrm * (width / 2 + WALL / 2)
            obs.append(Box((float(c[0]), float(c[1])), (9.0, WALL), a))
        obs += [Box((-3.2, 3.6), (WALL, 5.0), 0.0), Box((3.2, -3.6), (WALL, 5.0), 0.0)]
        crossing = both_ways(rng, obs, n, ((-7.4, -5.4), (-4.5, 1.0)), ((4.5, -1.0), (7.4, 5.4)), radius)
        return None if crossing is None else (*crossing, obs)

    return draw(make, seed, radius)


def pillars(n, seed, radius=0.3, pitch=2.2, r=0.35):
    """A grid of round pillars (a parking garage) between the two sides, both ways."""

    def make(rng):
        obs = enclosure(14.0, 12.0)
        for x in np.arange(-4.4, 4.5, pitch):
            for y in np.arange(-4.4, 4.5, pitch):
                obs.append(Circle((float(x + rng.uniform(-0.2, 0.2)), float(y + rng.uniform(-0.2, 0.2))), r))
        crossing = both_ways(rng, obs, n, ((-6.6, -5.4), (-5.2, 5.4)), ((5.2, -5.4), (6.6, 5.4)), radius)
        return None if crossing is None else (*crossing, obs)

    return draw(make, seed, radius)


CATALOGUE = [  # (name stem, robots, make(robots))
    ("f-plus-2.0", 8, lambda n: plus(n, 2.0, 700)),
    ("f-plus-1.4", 4, lambda n: plus(n, 1.4, 701)),
    ("f-ring", 8, lambda n: ring(n, 710)),
    ("f-ring", 12, lambda n: ring(n, 711)),
    ("f-zigzag-1.4", 6, lambda n: zigzag(n, 1.4, 720)),
    ("f-zigzag-2.0", 8, lambda n: zigzag(n, 2.0, 721)),
    ("f-slanted-1.6", 6, lambda n: slanted(n, 1.6, 730)),
    ("f-pillars", 10, lambda n: pillars(n, 740)),
]


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="/tmp/unseen")
    ap.add_argument("--seed-offset", type=int, default=0, help="added to every layout seed (0: the documented files)")
    ap.add_argument("--robots", type=int, default=0, help="robots in every layout (0: the catalogue's counts)")
    args = ap.parse_args(argv)
    if args.robots < 0 or args.robots == 1:
        ap.error("--robots must be 0 (the catalogue's) or at least 2")
    make_map_bench.SEED_OFFSET = args.seed_offset
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    written = set()
    for stem, robots, make in CATALOGUE:
        n = args.robots or robots
        if stem.startswith("f-plus") and n % 4:
            n = max(4, n - n % 4)  # a quarter of the robots at each arm's end
        name = f"{stem}-{n}"
        if name in written:  # the two rings at one count: the second is another layout
            name = f"{stem}-{n}-b"
        try:
            starts, goals, obstacles = make(n)
        except RuntimeError as exc:  # too many robots for the layout's start and goal areas
            print(f"skipped {name}: {exc}")
            continue
        (out / f"{name}.yaml").write_text(
            yaml.safe_dump(scene(name, starts, goals, obstacles), sort_keys=False, width=200)
        )
        written.add(name)
    print(f"wrote {len(written)} scenarios to {out}")


if __name__ == "__main__":
    main()
