"""Big maps (a thousand boxes): the planner's tiled SDF and ORCA's roadmap against their plain forms.

Both are exact reductions of work, so each is compared with the computation it replaces: the torch SDF
below a cap (simplan/obstacle_tiles.py) gives the full SDF's floats and the clearance hinges' gradients
bitwise; ORCA's roadmap asks RVO2 only about segments that do not certainly run through an obstacle
(planners/interior_raster.py) and is the roadmap of asking about every pair."""

from pathlib import Path

import numpy as np
import pyrvo
import pytest
import torch

from planners import orca
from planners.interior_raster import InteriorRaster
from simplan.geometry import Box, Circle, ObstacleField
from simplan.loaders import load_scenario
from simplan.obstacle_tiles import TILES_FROM

M = Path(__file__).parent / "data" / "movingai"
ROOM = f"{M}/room-32-32-4.map@{M}/room-32-32-4-random-1.scen:8"


def _mixed_field(seed=0, count=120):
    """Circles, axis-aligned and rotated boxes, overlapping, in a 40 m square."""
    rng = np.random.default_rng(seed)
    obs = []
    for _ in range(count):
        c = (float(rng.uniform(0, 40)), float(rng.uniform(0, 40)))
        if rng.random() < 0.3:
            obs.append(Circle(c, float(rng.uniform(0.1, 1.5))))
        else:
            yaw = float(rng.choice([0.0, rng.uniform(-1.5, 1.5)]))
            obs.append(Box(c, (float(rng.uniform(0.2, 4)), float(rng.uniform(0.2, 4))), yaw))
    return ObstacleField(obs)


@pytest.mark.parametrize("dtype", [torch.float32, torch.float64])
def test_tiled_sdf_is_the_full_sdf_below_the_cap_and_its_hinges_gradients(dtype):
    rng = np.random.default_rng(1)
    fields = [(_mixed_field(), 45.0), (load_scenario(ROOM).obstacle_field, 34.0)]
    for field, size in fields:
        assert len(field) >= TILES_FROM
        for cap in (0.35, 0.9):
            x = torch.as_tensor(rng.uniform(-3, size + 3, (4, 300, 2)), dtype=dtype).requires_grad_(True)
            full, tiled = field.sdf_torch(x), field.sdf_torch(x, below=cap)
            near = full < cap
            assert 100 < int(near.sum()) < x.shape[0] * x.shape[1]  # (both kinds of point present)
            assert torch.equal(full[near], tiled[near]) and bool((tiled[~near] >= cap).all())
            grads = []
            for d in (full, tiled):
                cost = sum((torch.relu(ds - d) ** 2).sum() for ds in (cap, 0.6 * cap))
                grads.append((cost, *torch.autograd.grad(cost, x, retain_graph=True)))
            assert torch.equal(grads[0][0], grads[1][0]) and torch.equal(grads[0][1], grads[1][1])


def test_a_small_field_is_measured_whole():
    """Under TILES_FROM obstacles `below` changes nothing: the full SDF everywhere."""
    field = ObstacleField([Circle((0.0, 0.0), 1.0), Box((3.0, 0.0), (1.0, 2.0), 0.3)])
    x = torch.as_tensor(np.random.default_rng(2).uniform(-5, 8, (50, 2)))
    assert torch.equal(field.sdf_torch(x), field.sdf_torch(x, below=0.3))


def _roadmap(scenario, ask_all: bool, monkeypatch):
    radius = scenario.robot_radius + orca.MARGIN
    sim = pyrvo.RVOSimulator(orca.DT, orca.NEIGHBOR_DIST, 1, orca.TIME_HORIZON, orca.TIME_HORIZON_OBST, radius, 1.0)
    polygons = [orca.obstacle_polygon(o) for o in scenario.obstacles]
    for poly in polygons:
        sim.add_obstacle([tuple(map(float, v)) for v in poly])
    sim.process_obstacles()
    asked = []
    visible = orca.Roadmap.visible

    def counted(self, p, q):
        asked.append(1)
        return visible(self, p, q)

    with monkeypatch.context() as m:
        m.setattr(orca.Roadmap, "visible", counted)
        if ask_all:  # the plain double loop the raster replaces
            m.setattr(orca.Roadmap, "_candidate_pairs",
                      lambda self, pts, field: ((i, j) for i in range(len(self.nodes)) for j in range(i + 1, len(pts))))  # fmt: skip
        road = orca.Roadmap(sim, polygons, scenario.goals, radius, scenario.obstacle_field)
    return road, len(asked)


def test_roadmap_asks_fewer_pairs_and_is_the_roadmap_of_asking_all(monkeypatch, tmp_path):
    """room-32-32-4 (130 boxes) and a field of circles, axis-aligned and rotated boxes (the raster marks
    only the first two) with four robots: the same nodes and shortest distances, far fewer queries."""
    import yaml

    field = _mixed_field(seed=3, count=60)
    robots = [{"start": [-2.0, 2.0 + 9 * i], "goal": [42.0, 38.0 - 9 * i]} for i in range(4)]
    spec = {"name": "mixed", "robot_radius": 0.3, "robots": robots, "obstacles": [o.to_dict() for o in field.obstacles]}
    (tmp_path / "mixed.yaml").write_text(yaml.safe_dump(spec))
    for name in (ROOM, str(tmp_path / "mixed.yaml")):
        scenario = load_scenario(name)
        plain, asked_all = _roadmap(scenario, True, monkeypatch)
        road, asked = _roadmap(scenario, False, monkeypatch)
        assert np.array_equal(plain.nodes, road.nodes) and np.array_equal(plain.dist, road.dist)
        assert np.isfinite(road.dist).any() and asked < 0.5 * asked_all


def test_raster_marks_only_points_deep_inside():
    field = _mixed_field(seed=4)
    raster = InteriorRaster(field)
    p = np.random.default_rng(5).uniform(-2, 42, (20000, 2))
    inside = raster.inside(p)
    assert inside.sum() > 1000
    assert (field.sdf(p[inside]) <= -0.01 + 1e-9).all()  # (DEEP_M inside, every marked sample)


def test_segment_clearance_within_is_the_full_search_below_it():
    """feasibility.segment_obstacle_clearance(..., within=w) searches only the segment-obstacle pairs
    whose bounding boxes come within w: below w the very values and fractions of searching every pair,
    +inf elsewhere; and check_plan (which asks within its clearance) reports the same violations as
    with every pair searched."""
    from simplan import feasibility

    field = _mixed_field(seed=6)
    rng = np.random.default_rng(7)
    a = rng.uniform(-2, 42, (300, 2))
    b = a + rng.normal(0, 1.5, (300, 2))
    full_v, full_f = feasibility.segment_obstacle_clearance(a, b, field)
    for w in (0.35, 1.0):
        v, f = feasibility.segment_obstacle_clearance(a, b, field, within=w)
        below = full_v < w
        assert 50 < below.sum() and np.array_equal(v[below], full_v[below]) and np.array_equal(f[below], full_f[below])
        assert (v[~below] >= w).all()


def test_check_plan_on_a_grid_map_is_the_check_with_every_pair_searched(monkeypatch):
    from simplan import feasibility

    scenario = load_scenario(ROOM)
    rng = np.random.default_rng(8)
    walk = scenario.starts[:, None] + np.cumsum(rng.normal(0, 0.4, (scenario.n_robots, 60, 2)), axis=1)
    plan = np.concatenate([scenario.starts[:, None], walk], axis=1)
    got = feasibility.check_plan(plan, scenario, dt=0.5)
    full = feasibility.segment_obstacle_clearance
    monkeypatch.setattr(feasibility, "segment_obstacle_clearance", lambda a, b, field, within=None: full(a, b, field))
    assert got["violation_count"] > 3 and got == feasibility.check_plan(plan, scenario, dt=0.5)


def test_nearest_obstacle_below_a_cap_and_the_polish_hinges():
    """ObstacleField.nearest(points, below) (the time polish's obstacle hinges): where the nearest
    obstacle is closer than `below`, the very distance and normal of measuring every obstacle; and the
    hinges' value and gradient bitwise the same as with every obstacle measured."""
    from planners.diffusion.time_polish import obstacle_hinges

    rng = np.random.default_rng(10)
    for field, size in ((_mixed_field(seed=11), 45.0), (load_scenario(ROOM).obstacle_field, 34.0)):
        p = rng.uniform(-3, size + 3, (3000, 2))
        d_all, n_all = field.nearest(p)
        for below in (0.4, 1.0):
            d, n = field.nearest(p, below=below)
            near = d_all < below
            assert 200 < near.sum() < len(p)
            assert np.array_equal(d[near], d_all[near]) and np.array_equal(n[near], n_all[near])
            assert (d[~near] >= below).all()
        x = p.reshape(30, 100, 2)
        tiled = obstacle_hinges(x, field, (0.45, 0.35), (1.0, 30.0))

        whole = obstacle_hinges(x, _Whole(field), (0.45, 0.35), (1.0, 30.0))
        assert tiled[0] == whole[0] > 0 and np.array_equal(tiled[1], whole[1])


class _Whole:
    """A field whose nearest obstacle is always found by measuring every obstacle."""

    def __init__(self, field):
        self.field = field

    def nearest(self, points, below=None):
        return self.field.nearest(points)


def test_too_many_tile_entries_measure_the_field_whole(monkeypatch):
    """Big obstacles over many tiles would make long lists (ENTRIES_MAX): then every point is measured
    against every obstacle, as without a cap."""
    from simplan import obstacle_tiles

    monkeypatch.setattr(obstacle_tiles, "ENTRIES_MAX", 10)
    field = _mixed_field(seed=12)
    x = torch.as_tensor(np.random.default_rng(13).uniform(-3, 45, (500, 2)))
    assert torch.equal(field.sdf_torch(x, below=0.4), field.sdf_torch(x))
    d, n = field.nearest(x.numpy(), below=0.4)
    assert np.array_equal(d, field.nearest(x.numpy())[0])


def test_numpy_sdf_below_a_cap_and_the_plan_clearance():
    """ObstacleField.sdf(points, below): the very floats of the full SDF below the cap, ≥ it elsewhere;
    plan.min_obstacle_clearance (tiled below 2 m, whole where a plan never comes that near) is the
    minimum over every robot's dense samples measured whole."""
    from simplan.geometry import segment_points
    from simplan.plan import min_obstacle_clearance

    rng = np.random.default_rng(14)
    for field, size in ((_mixed_field(seed=15), 45.0), (load_scenario(ROOM).obstacle_field, 34.0)):
        p = rng.uniform(-3, size + 3, (4000, 2))
        full = field.sdf(p)
        for below in (0.4, 2.0):
            tiled = field.sdf(p, below=below)
            near = full < below
            assert 200 < near.sum() < len(p)
            assert np.array_equal(tiled[near], full[near]) and (tiled[~near] >= below).all()
        paths = np.cumsum(rng.normal(0, 0.5, (3, 40, 2)), axis=1) + rng.uniform(5, size - 5, (3, 1, 2))
        far = np.stack([np.linspace([-60.0, -60.0], [-50.0, -60.0], 40)])  # > 2 m from every obstacle
        for plan in (paths, far):
            whole = min(field.sdf(segment_points(q)).min() for q in plan)
            assert min_obstacle_clearance(plan, field) == whole


def test_tiled_sdf_far_from_the_origin_in_float32():
    """A map 1000 km from the origin and float32 points (their spacing there is 6 cm, past the tiles'
    1 cm margin): the values below the cap are still the full SDF's (the tile of a point is found in
    float64; a guard only: this sample passed with the float32 tile arithmetic too)."""
    rng = np.random.default_rng(16)
    shift = 1.0e6
    base = _mixed_field(seed=17)
    field = ObstacleField([Circle((o.center[0] + shift, o.center[1] + shift), o.radius) if isinstance(o, Circle)
                           else Box((o.center[0] + shift, o.center[1] + shift), o.size, o.yaw) for o in base.obstacles])  # fmt: skip
    x = torch.as_tensor(rng.uniform(-3, 45, (6000, 2)) + shift, dtype=torch.float32)
    full, tiled = field.sdf_torch(x), field.sdf_torch(x, below=0.4)
    near = full < 0.4
    assert near.sum() > 300 and torch.equal(full[near], tiled[near]) and bool((tiled[~near] >= 0.4).all())
