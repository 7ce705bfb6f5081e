"""Map families that are NOT in the map benchmark's catalogue, for a generalisation check (docs/maps.md,
eleventh session): a plus-shaped crossing, a ring around a block, a zig-zag of staggered walls, a slanted
(rotated) channel, a grid of pillars. Deterministic from fixed seeds, drawn and checked like the
benchmark's layouts (make_map_bench.draw: valid starts and goals, every goal reachable).

    python -m scripts.maps.make_unseen_families [--out /tmp/unseen]   # from the repository root
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np
import yaml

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
        ends = [
            ((L - 1.6, -h + 0.4), (L - 0.4, h - 0.4)),
            ((-L + 0.4, -h + 0.4), (-L + 1.6, h - 0.4)),
            ((-h + 0.4, L - 1.6), (h - 0.4, L - 0.4)),
            ((-h + 0.4, -L + 0.4), (h - 0.4, -L + 1.6)),
        ]
        k = n // 4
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


CATALOGUE = [
    ("f-plus-2.0-8", lambda: plus(8, 2.0, 700)),
    ("f-plus-1.4-4", lambda: plus(4, 1.4, 701)),
    ("f-ring-8", lambda: ring(8, 710)),
    ("f-ring-12", lambda: ring(12, 711)),
    ("f-zigzag-1.4-6", lambda: zigzag(6, 1.4, 720)),
    ("f-zigzag-2.0-8", lambda: zigzag(8, 2.0, 721)),
    ("f-slanted-1.6-6", lambda: slanted(6, 1.6, 730)),
    ("f-pillars-10", lambda: pillars(10, 740)),
]


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="/tmp/unseen")
    out = Path(ap.parse_args(argv).out)
    out.mkdir(parents=True, exist_ok=True)
    for name, make in CATALOGUE:
        starts, goals, obstacles = make()
        (out / f"{name}.yaml").write_text(
            yaml.safe_dump(scene(name, starts, goals, obstacles), sort_keys=False, width=200)
        )
    print(f"wrote {len(CATALOGUE)} scenarios to {out}")


if __name__ == "__main__":
    main()
