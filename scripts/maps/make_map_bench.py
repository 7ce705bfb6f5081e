"""Generate the map benchmark: ≥ 40 scenario YAML files in five families, deterministic from seeds.

  a-field-*     random fields of circles and boxes at three densities, N = 4–16
  b-door-*, b-corridor-*, b-bottleneck-*   walls with doorways, corridors between rooms, funnels:
                robots must wait or pass one at a time
  c-rooms-*, c-shelves-*   rooms joined by doors on a grid; warehouse shelves and aisles (boxes)
  d-highway-*   lanes separated by dividers inside walls, 15–30 m long, traffic both ways
  e-blocks-*    four groups in the corners crossing diagonally between four square blocks (ORCA's
                "Blocks" example), 16, 36, 64 and 100 robots

Every layout is drawn from numpy's generator seeded by (family, index); a drawn layout is kept only if
the starts and goals are valid for the robot radius and every goal is reachable from its start on the
occupancy grid inflated by radius + 0.1 m (the map leaves a solution; waiting may still be needed).

    python scripts/maps/make_map_bench.py [--out scripts/maps/scenarios]
    python scripts/maps/make_map_bench.py --seed-offset 1000 --max-robots 16 --out /tmp/heldout   # held out
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np
import yaml
from scipy import ndimage

from simplan.geometry import Box, Circle, ObstacleField, rasterize

WALL = 0.4  # wall thickness (m)


def wall(x0, y0, x1, y1) -> Box:
    """Axis-aligned wall (box) from (x0, y0) to (x1, y1), thickened to WALL where it is a line."""
    cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
    return Box((cx, cy), (max(abs(x1 - x0), WALL), max(abs(y1 - y0), WALL)), 0.0)


def enclosure(w, h) -> list[Box]:
    """Four walls around the rectangle [-w/2, w/2] × [-h/2, h/2] (inner faces on its border)."""
    a, b = w / 2 + WALL / 2, h / 2 + WALL / 2
    return [wall(-a, -b, a, -b), wall(-a, b, a, b), wall(-a, -b, -a, b), wall(a, -b, a, b)]


def wall_with_gaps(axis: str, at: float, lo: float, hi: float, gaps: list[tuple[float, float]]) -> list[Box]:
    """A wall along `axis` ('x': horizontal at y = at; 'y': vertical at x = at) from lo to hi, with
    openings (centre, width)."""
    cuts = sorted((c - w / 2, c + w / 2) for c, w in gaps)
    pieces, start = [], lo
    for a, b in cuts:
        if a > start:
            pieces.append((start, a))
        start = b
    if hi > start:
        pieces.append((start, hi))
    return [wall(p, at, q, at) if axis == "x" else wall(at, p, at, q) for p, q in pieces]


def reachable(obstacles, starts, goals, radius) -> bool:
    """Every goal in the same free component as its start on the grid inflated by radius + 0.1 m."""
    if not obstacles:
        return True
    pts = np.concatenate([starts, goals])
    lo, hi = pts.min(0) - 2.0, pts.max(0) + 2.0
    grid = rasterize(ObstacleField(obstacles), tuple(lo), tuple(hi), 0.1)
    labels, _ = ndimage.label(grid.values > radius + 0.1, structure=np.ones((3, 3)))
    h, w = labels.shape

    def lab(p):
        r, c = grid.world_to_cell(np.asarray(p, float))
        return labels[int(np.clip(r, 0, h - 1)), int(np.clip(c, 0, w - 1))]

    return all(lab(s) != 0 and lab(s) == lab(g) for s, g in zip(starts, goals))


def valid(obstacles, starts, goals, radius, sep=None, clear=None) -> bool:
    sep = 2 * radius + 0.4 if sep is None else sep
    clear = radius + 0.15 if clear is None else clear
    f = ObstacleField(obstacles)
    for pts in (starts, goals):
        d = np.linalg.norm(pts[:, None] - pts[None], axis=-1) + 1e9 * np.eye(len(pts))
        if d.min() < sep or (obstacles and f.sdf(pts).min() < clear):
            return False
    return reachable(obstacles, starts, goals, radius)


def both_ways(rng, obstacles, n, left_box, right_box, radius):
    """n spare points on each side; n // 2 robots go left → right, the rest right → left, each to a spare
    point of the other side: (starts, goals), or None when a side has no room."""
    left = free_points(rng, obstacles, n, left_box, radius, 2 * radius + 0.5)
    right = free_points(rng, obstacles, n, right_box, radius, 2 * radius + 0.5)
    if left is None or right is None:
        return None
    k = n // 2
    return np.concatenate([left[:k], right[: n - k]]), np.concatenate([right[n - k :], left[k:]])


def free_points(rng, obstacles, n, box, radius, sep, tries=4000):
    """n points uniform in box ((x0, y0), (x1, y1)), clear of obstacles and ≥ sep apart (or None)."""
    f = ObstacleField(obstacles)
    pts: list[np.ndarray] = []
    for _ in range(tries):
        p = rng.uniform(box[0], box[1])
        if (not obstacles or f.sdf(p) > radius + 0.3) and all(np.linalg.norm(p - q) >= sep for q in pts):
            pts.append(p)
            if len(pts) == n:
                return np.array(pts)
    return None


def scene(name, starts, goals, obstacles, radius=0.3) -> dict:
    return {
        "name": name,
        "robot_radius": float(radius),
        "robots": [
            {
                "start": [round(float(s[0]), 3), round(float(s[1]), 3)],
                "goal": [round(float(g[0]), 3), round(float(g[1]), 3)],
            }
            for s, g in zip(starts, goals)
        ],
        "obstacles": [o.to_dict() for o in _round_obstacles(obstacles)],
    }


SEED_OFFSET = 0  # added to every layout's seed: --seed-offset draws a held-out set of the same families


def draw(make, seed: int, radius: float):
    """Call make(rng) → (starts, goals, obstacles) until the layout is valid (bounded tries)."""
    rng = np.random.default_rng(seed + SEED_OFFSET)
    for _ in range(300):
        out = make(rng)
        if out is not None and valid(out[2], out[0], out[1], radius):
            return out
    raise RuntimeError(f"no valid layout for seed {seed}")


def _round_obstacles(obs):
    out = []
    for o in obs:
        if isinstance(o, Circle):
            out.append(Circle(tuple(round(float(v), 3) for v in o.center), round(float(o.radius), 3)))
        else:
            out.append(
                Box(
                    tuple(round(float(v), 3) for v in o.center),
                    tuple(round(float(v), 3) for v in o.size),
                    round(float(o.yaw), 3),
                )
            )
    return out


# ---------------------------------------------------------------- (a) random fields


def field(n, density, seed, radius=0.3):
    side = 10.0 if n <= 8 else 12.0
    count = {"sparse": 4, "medium": 8, "dense": 13}[density] * (1 if n <= 8 else 1.4)

    def make(rng):
        obs = []
        for _ in range(int(count)):
            c = tuple(rng.uniform(-side / 2 + 1.5, side / 2 - 1.5, 2))
            if rng.random() < 0.5:
                obs.append(Circle(c, float(rng.uniform(0.3, 0.9))))
            else:
                obs.append(Box(c, tuple(rng.uniform(0.4, 1.6, 2)), float(rng.uniform(-math.pi, math.pi))))
        obs = _round_obstacles(obs)
        box = ((-side / 2, -side / 2), (side / 2, side / 2))
        pts = free_points(rng, obs, 2 * n, box, radius, 2 * radius + 0.5)
        if pts is None:
            return None
        return pts[:n], pts[n:], obs

    return draw(make, seed, radius)


# ---------------------------------------------------------------- (b) doorways, corridors, bottlenecks


def doorway(n, width, seed, radius=0.3, doors=1):
    """A room 12 × 10 split by a wall at x = 0 with `doors` openings; robots cross sides both ways."""
    w, h = 12.0, 10.0

    def make(rng):
        ys = [0.0] if doors == 1 else list(np.linspace(-h / 4, h / 4, doors) + rng.uniform(-0.5, 0.5))
        obs = enclosure(w, h) + wall_with_gaps("y", 0.0, -h / 2, h / 2, [(y, width) for y in ys])
        lbox = ((-w / 2 + 0.6, -h / 2 + 0.6), (-1.5, h / 2 - 0.6))
        rbox = ((1.5, -h / 2 + 0.6), (w / 2 - 0.6, h / 2 - 0.6))
        crossing = both_ways(rng, obs, n, lbox, rbox, radius)
        return None if crossing is None else (*crossing, obs)

    return draw(make, seed, radius)


def corridor(n, width, length, seed, radius=0.3):
    """Two 6 × 8 rooms joined by a corridor of `width` and `length`; the rooms' teams swap rooms."""
    rw, rh = 6.0, 8.0
    x_in = length / 2  # corridor spans x ∈ [−x_in, x_in]

    def make(rng):
        obs = [
            wall(-x_in - rw, -rh / 2 - WALL / 2, -x_in, -rh / 2 - WALL / 2),
            wall(-x_in - rw, rh / 2 + WALL / 2, -x_in, rh / 2 + WALL / 2),
            wall(x_in, -rh / 2 - WALL / 2, x_in + rw, -rh / 2 - WALL / 2),
            wall(x_in, rh / 2 + WALL / 2, x_in + rw, rh / 2 + WALL / 2),
            wall(-x_in - rw - WALL / 2, -rh / 2, -x_in - rw - WALL / 2, rh / 2),
            wall(x_in + rw + WALL / 2, -rh / 2, x_in + rw + WALL / 2, rh / 2),
            # room walls facing the corridor, with the corridor's mouth
            *wall_with_gaps("y", -x_in - WALL / 2, -rh / 2, rh / 2, [(0.0, width)]),
            *wall_with_gaps("y", x_in + WALL / 2, -rh / 2, rh / 2, [(0.0, width)]),
            # corridor walls
            Box((0.0, width / 2 + WALL / 2), (length + 2 * WALL, WALL), 0.0),
            Box((0.0, -width / 2 - WALL / 2), (length + 2 * WALL, WALL), 0.0),
        ]
        lbox = ((-x_in - rw + 0.6, -rh / 2 + 0.6), (-x_in - 1.0, rh / 2 - 0.6))
        rbox = ((x_in + 1.0, -rh / 2 + 0.6), (x_in + rw - 0.6, rh / 2 - 0.6))
        crossing = both_ways(rng, obs, n, lbox, rbox, radius)
        return None if crossing is None else (*crossing, obs)

    return draw(make, seed, radius)


def bottleneck(n, width, seed, radius=0.3):
    """A funnel: everyone starts in a wide area on the left and must pass one gap to goals on the right."""
    w, h = 14.0, 10.0

    def make(rng):
        gap_half = width / 2 + WALL / 2
        obs = enclosure(w, h) + _funnel(gap_half, h)
        a = free_points(
            rng, obs, n, ((-w / 2 + 0.6, -h / 2 + 0.6), (-3.0, h / 2 - 0.6)), radius, 2 * radius + 0.5
        )
        b = free_points(
            rng, obs, n, ((2.5, -h / 2 + 0.6), (w / 2 - 0.6, h / 2 - 0.6)), radius, 2 * radius + 0.5
        )
        if a is None or b is None:
            return None
        return a, b, obs

    return draw(make, seed, radius)


def _funnel(gap_half, h):
    """Two straight walls from the room's top/bottom corners at x = −2 to the gap at x = 1."""
    out = []
    for sign in (1, -1):
        p, q = np.array([-2.0, sign * h / 2]), np.array([1.0, sign * gap_half])
        c, d = (p + q) / 2, q - p
        out.append(
            Box(
                (float(c[0]), float(c[1])),
                (float(np.linalg.norm(d)) + WALL, WALL),
                float(math.atan2(d[1], d[0])),
            )
        )
    return _round_obstacles(out)


# ---------------------------------------------------------------- (c) rooms and doors, warehouse shelves


def rooms(rows, cols, n, seed, radius=0.3, room=4.0, door=1.2):
    """rows × cols rooms of `room` metres on a grid, every interior wall with one door at a random place;
    robots start in random rooms and go to other rooms."""
    w, h = cols * room, rows * room

    def make(rng):
        obs = enclosure(w, h)
        for c in range(1, cols):  # vertical interior walls
            x = -w / 2 + c * room
            gaps = [(-h / 2 + (r + rng.uniform(0.3, 0.7)) * room, door) for r in range(rows)]
            obs += wall_with_gaps("y", x, -h / 2, h / 2, gaps)
        for r in range(1, rows):
            y = -h / 2 + r * room
            gaps = [(-w / 2 + (c + rng.uniform(0.3, 0.7)) * room, door) for c in range(cols)]
            obs += wall_with_gaps("x", y, -w / 2, w / 2, gaps)
        obs = _round_obstacles(obs)
        pts = free_points(
            rng,
            obs,
            2 * n,
            ((-w / 2 + 0.5, -h / 2 + 0.5), (w / 2 - 0.5, h / 2 - 0.5)),
            radius,
            2 * radius + 0.5,
        )
        if pts is None:
            return None
        s, g = pts[:n], pts[n:]
        room_of = lambda p: (int((p[0] + w / 2) // room), int((p[1] + h / 2) // room))  # noqa: E731
        if sum(room_of(a) == room_of(b) for a, b in zip(s, g)) > n // 4:
            return None  # most robots must change rooms
        return s, g, obs

    return draw(make, seed, radius)


def shelves(n_shelves, length, aisle, n, seed, radius=0.3, cross_aisle=False):
    """Warehouse: parallel shelves (1 m deep boxes) with aisles between, inside walls; robots start at
    the docks on the left and right and go to pick points in the aisles (and back the other way)."""
    depth = 1.0
    w = length + 6.0
    h = n_shelves * depth + (n_shelves + 1) * aisle

    def make(rng):
        obs = enclosure(w, h)
        ys = [-h / 2 + aisle + depth / 2 + i * (depth + aisle) for i in range(n_shelves)]
        for y in ys:
            if cross_aisle:
                half = (length - aisle) / 2
                obs += [
                    Box((-(aisle + half) / 2, y), (half, depth), 0.0),
                    Box(((aisle + half) / 2, y), (half, depth), 0.0),
                ]
            else:
                obs.append(Box((0.0, y), (length, depth), 0.0))
        aisles = [-h / 2 + aisle / 2 + i * (depth + aisle) for i in range(n_shelves + 1)]
        k = n // 2
        docks = free_points(
            rng,
            obs,
            n,
            ((-w / 2 + 0.5, -h / 2 + 0.5), (-length / 2 - 0.8, h / 2 - 0.5)),
            radius,
            2 * radius + 0.4,
        )
        docks_r = free_points(
            rng,
            obs,
            n,
            ((length / 2 + 0.8, -h / 2 + 0.5), (w / 2 - 0.5, h / 2 - 0.5)),
            radius,
            2 * radius + 0.4,
        )
        if docks is None or docks_r is None:
            return None
        picks = []
        for _ in range(4000):
            if len(picks) == n:
                break
            p = np.array(
                [rng.uniform(-length / 2 + 0.5, length / 2 - 0.5), aisles[rng.integers(len(aisles))]]
            )
            if all(np.linalg.norm(p - q) >= 2 * radius + 0.6 for q in picks):
                picks.append(p)
        if len(picks) < n:
            return None
        picks = np.array(picks)
        starts = np.concatenate([docks[:k], picks[k:]])
        goals = np.concatenate([picks[:k], docks_r[: n - k]])
        return starts, goals, _round_obstacles(obs)

    return draw(make, seed, radius)


# ---------------------------------------------------------------- (d) highways


def highway(length, lanes, n, seed, radius=0.3, lane_w=2.0, gaps=2):
    """A walled road `length` long with `lanes` lanes split by dividers (with `gaps` openings each);
    robots start near one end and go to the far end, both directions, some changing lanes."""
    h = lanes * lane_w

    def make(rng):
        obs = enclosure(length, h)
        for i in range(1, lanes):
            y = -h / 2 + i * lane_w
            xs = [
                (x + rng.uniform(-1.0, 1.0), 1.6)
                for x in np.linspace(-length / 2, length / 2, gaps + 2)[1:-1]
            ]
            obs += [
                Box(o.center, (o.size[0], 0.2), 0.0)
                for o in wall_with_gaps("x", y, -length / 2 + 3.0, length / 2 - 3.0, xs)
            ]
        centres = [-h / 2 + (i + 0.5) * lane_w for i in range(lanes)]
        depth = -(-n // lanes) + 1  # slots per lane at each end: one more than needed, for choice
        xs = length / 2 - 0.8 - 1.2 * np.arange(depth)
        slots = np.array([[x, y] for x in xs for y in centres])  # east end; the west end is mirrored
        east_end, west_end = rng.permutation(len(slots))[:n], rng.permutation(len(slots))[:n]
        jitter = rng.uniform(-0.15, 0.15, (2, n, 2))
        starts, goals = [], []
        for i in range(n):  # even i eastbound (west end → east end), odd i westbound
            w_pt = slots[west_end[i]] * (-1, 1) + jitter[0, i]
            e_pt = slots[east_end[i]] + jitter[1, i]
            starts.append(w_pt if i % 2 == 0 else e_pt)
            goals.append(e_pt if i % 2 == 0 else w_pt)
        s, g = np.array(starts), np.array(goals)
        return s, g, _round_obstacles(obs)

    return draw(make, seed, radius)


# ---------------------------------------------------------------- (e) four blocks


def blocks(n, seed, radius=0.3, block=6.0, street=3.0, spacing=1.1):
    """ORCA's Blocks example: four square blocks around the origin with streets `street` wide between
    them, n/4 robots in a grid in each corner, each going to the diagonally opposite corner."""
    k = int(round(math.sqrt(n / 4)))
    assert 4 * k * k == n

    def make(rng):
        c = street / 2 + block / 2
        obs = [Box((sx * c, sy * c), (block, block), 0.0) for sx in (-1, 1) for sy in (-1, 1)]
        corner = street / 2 + block + 1.0 + (k - 1) * spacing / 2  # group centre, just outside the blocks
        starts, goals = [], []
        off = (np.arange(k) - (k - 1) / 2) * spacing
        jitter = rng.uniform(-0.05, 0.05, (4, k, k, 2))
        for q, (sx, sy) in enumerate(((-1, -1), (1, -1), (1, 1), (-1, 1))):
            for a in range(k):
                for b in range(k):
                    p = np.array([sx * corner + off[a], sy * corner + off[b]]) + jitter[q, a, b]
                    starts.append(p)
                    goals.append(-p)  # the opposite corner, mirrored formation
        return np.array(starts), np.array(goals), obs

    return draw(make, seed, radius)


def catalogue() -> list[tuple[str, callable]]:
    files = []
    for i, density in enumerate(("sparse", "medium", "dense")):
        for j, n in enumerate((4, 8, 12, 16)):
            files.append(
                (f"a-field-{density}-{n}", lambda n=n, d=density, s=100 + 10 * i + j: field(n, d, s))
            )
    files.append(("a-field-medium-6-r015", lambda: (*field(6, "medium", 131, 0.15), 0.15)))
    files.append(("a-field-sparse-6-r06", lambda: (*field(6, "sparse", 132, 0.6), 0.6)))
    for name, f in (
        ("b-door-1.2-4", lambda: doorway(4, 1.2, 200)),
        ("b-door-1.6-6", lambda: doorway(6, 1.6, 201)),
        ("b-door-2.4-10", lambda: doorway(10, 2.4, 202)),
        ("b-twodoors-1.4-8", lambda: doorway(8, 1.4, 203, doors=2)),
        ("b-door-2.0-6-r06", lambda: (*doorway(6, 2.0, 204, 0.6), 0.6)),
        ("b-corridor-1.4x4-4", lambda: corridor(4, 1.4, 4.0, 210)),
        ("b-corridor-2.0x6-6", lambda: corridor(6, 2.0, 6.0, 211)),
        ("b-corridor-1.6x3-8", lambda: corridor(8, 1.6, 3.0, 212)),
        ("b-bottleneck-1.2-6", lambda: bottleneck(6, 1.2, 220)),
        ("b-bottleneck-1.8-10", lambda: bottleneck(10, 1.8, 221)),
        ("c-rooms-2x2-4", lambda: rooms(2, 2, 4, 300)),
        ("c-rooms-2x2-8", lambda: rooms(2, 2, 8, 301)),
        ("c-rooms-3x3-8", lambda: rooms(3, 3, 8, 302)),
        ("c-rooms-3x3-12", lambda: rooms(3, 3, 12, 303)),
        ("c-rooms-2x3-6-r015", lambda: (*rooms(2, 3, 6, 304, 0.15, door=0.8), 0.15)),
        ("c-shelves-3x6-6", lambda: shelves(3, 6.0, 1.8, 6, 310)),
        ("c-shelves-4x10-8", lambda: shelves(4, 10.0, 1.8, 8, 311)),
        ("c-shelves-5x15-10", lambda: shelves(5, 15.0, 2.0, 10, 312)),
        ("c-shelves-4x12-cross-12", lambda: shelves(4, 12.0, 2.0, 12, 313, cross_aisle=True)),
        ("d-highway-15x2-6", lambda: highway(15.0, 2, 6, 400)),
        ("d-highway-20x3-8", lambda: highway(20.0, 3, 8, 401)),
        ("d-highway-30x3-12", lambda: highway(30.0, 3, 12, 402)),
        ("d-highway-30x2-8", lambda: highway(30.0, 2, 8, 403, gaps=3)),
        ("d-highway-20x4-12", lambda: highway(20.0, 4, 12, 404, lane_w=1.8)),
        ("d-highway-25x3-10-r045", lambda: (*highway(25.0, 3, 10, 405, 0.45, lane_w=2.4), 0.45)),
        ("e-blocks-16", lambda: blocks(16, 500)),
        ("e-blocks-36", lambda: blocks(36, 501)),
        ("e-blocks-64", lambda: blocks(64, 502)),
        ("e-blocks-100", lambda: blocks(100, 503)),
        ("e-blocks-16-narrow", lambda: blocks(16, 504, street=2.0, block=4.0)),
        ("e-blocks-36-narrow", lambda: blocks(36, 505, street=2.4, block=5.0)),
    ):
        files.append((name, f))
    return files


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(Path(__file__).parent / "scenarios"))
    ap.add_argument("--seed-offset", type=int, default=0,
                    help="added to every layout seed: a held-out set of the same families (0: the benchmark)")
    ap.add_argument("--max-robots", type=int, default=0, help="only files of at most this many robots (0: all)")
    args = ap.parse_args(argv)
    global SEED_OFFSET
    SEED_OFFSET = args.seed_offset
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    written = 0
    for name, make in catalogue():
        result = make()
        radius = result[3] if len(result) == 4 else 0.3
        starts, goals, obstacles = result[:3]
        if args.max_robots and len(starts) > args.max_robots:
            continue
        data = scene(name, starts, goals, obstacles, radius)
        (out / f"{name}.yaml").write_text(yaml.safe_dump(data, sort_keys=False, width=200))
        written += 1
    print(f"wrote {written} scenarios to {out}")


if __name__ == "__main__":
    main()
