"""Four crowd maps that are NOT in the map benchmark, for a held-out check of the baselines (docs/maps.md,
*Baselines on crowds*): 36 robots at 1.3 m between 5 m blocks with shuffled goals, 24 robots swapping
antipodally round a pillar, two groups of 16 swapping through a 3 m gap, 30 robots in a field of circles.

    python scripts/bench/heldout_crowds.py OUT_DIR
"""

import math
import sys
from pathlib import Path

import numpy as np
import yaml

from simplan.geometry import Box, Circle, ObstacleField
from simplan.scenario import Scenario, validate_layout


def dump(out: Path, name, starts, goals, obs, r=0.3):
    s = Scenario(name, np.array(starts), np.array(goals), obstacles=tuple(obs), robot_radius=r)
    validate_layout(s)
    (out / f"{name}.yaml").write_text(yaml.safe_dump(s.to_dict()))


def main(out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(7)
    # blocks with other spacing and size; goals mirrored, then shuffled within each group
    k, sp, street, block = 3, 1.3, 2.6, 5.0
    c = street / 2 + block / 2
    obs = [Box((sx * c, sy * c), (block, block), 0.0) for sx in (-1, 1) for sy in (-1, 1)]
    corner = street / 2 + block + 1.0 + (k - 1) * sp / 2
    off = (np.arange(k) - (k - 1) / 2) * sp
    quads = ((-1, -1), (1, -1), (1, 1), (-1, 1))
    st = [
        np.array([sx * corner + a, sy * corner + b]) + rng.uniform(-0.05, 0.05, 2)
        for sx, sy in quads
        for a in off
        for b in off
    ]
    mirrored = [-p for p in st]
    perm = rng.permutation(9)
    dump(out, "h-blocks-36-shuffled", st, [mirrored[(i // 9) * 9 + perm[i % 9]] for i in range(36)], obs)
    # 24 robots on a circle of radius 8 swapping antipodally round a pillar of radius 2
    ang = 2 * math.pi * np.arange(24) / 24
    st = [8 * np.array([math.cos(a), math.sin(a)]) for a in ang]
    dump(out, "h-circle-24-pillar", st, [-p for p in st], [Circle((0.0, 0.0), 2.0)])
    # two groups of 16 swapping sides through a 3 m gap in a wall
    st = [
        np.array([side * (4 + 1.1 * a), -1.65 + 1.1 * b])
        for side in (-1, 1)
        for a in range(4)
        for b in range(4)
    ]
    obs = [Box((0.0, 5.0), (0.4, 7.0)), Box((0.0, -5.0), (0.4, 7.0))]
    dump(out, "h-gap-32", st, [np.array([-p[0], p[1]]) for p in st], obs)
    # 30 robots, random starts and goals in a field of 12 circles
    obs = [Circle(tuple(map(float, rng.uniform(-7, 7, 2))), float(rng.uniform(0.4, 1.0))) for _ in range(12)]
    field = ObstacleField(tuple(obs))
    pts = []
    while len(pts) < 60:
        p = rng.uniform(-9, 9, 2)
        if field.sdf(p[None])[0] > 0.6 and all(np.linalg.norm(p - q) > 1.0 for q in pts):
            pts.append(p)
    dump(out, "h-field-30", pts[:30], pts[30:], obs)


if __name__ == "__main__":
    main(Path(sys.argv[1] if len(sys.argv) > 1 else "runs/heldout-maps"))
