"""ORCA baselines through `pyrvo` (RVO2): reactive collision avoidance, simulated forward into a Plan.

Every robot is an RVO2 agent (radius = robot_radius + a safety margin, max speed v_max) whose preferred
velocity points at its goal; ORCA picks, each 0.1 s step, the velocity closest to it that stays
collision-free for `time_horizon` seconds. The simulated positions are the plan (dt = the ORCA step, T
varies). Obstacles become RVO2 polygons: boxes exactly as their 4 corners, circles as the regular polygon
circumscribed about them, so the polygon contains the circle and clearing it clears the circle.

ORCA is local: heading straight at a goal behind an obstacle, a robot slides into the obstacle's shadow
and stops. So, as in RVO2's own Roadmap example, robots with obstacles around follow a visibility
roadmap (nodes just outside each polygon corner, shortest paths by Dijkstra): the preferred velocity
points at the goal when it is visible, else at the visible node with the shortest remaining path.
`roadmap=False` turns this off (pure goal-directed ORCA). Robot-robot avoidance stays purely ORCA.

Two registered variants, labelled for what they are:
  orca       plain ORCA (`bias` = 0). On a symmetric swap every preferred velocity points through the
             centre, ORCA's reciprocal halves cancel and the robots stop there: a deadlock, reported as
             `reached: false, deadlock: true` in plan.info (the plan is still returned, so physics
             reports the goal miss).
  orca-bias  the same with a fixed clockwise rotation of the preferred velocity while a robot is farther
             than `bias_distance` from its goal, a "keep right" convention that breaks the symmetry.
"""

from __future__ import annotations

import math

import numpy as np
import pyrvo
from scipy.sparse.csgraph import shortest_path

from planners.base import bool_option, number_option, reject_options
from planners.interior_raster import DEEP_M, InteriorRaster
from simplan.feasibility import MARGINS
from simplan.geometry import Box, Circle
from simplan.plan import Plan
from simplan.scenario import Scenario

DT = 0.1  # s, ORCA step and plan waypoint spacing
# m added to the agent radius: the plan is tracked by a PD controller, not followed exactly
MARGIN = MARGINS.orca
GOAL_TOL = 0.05  # m, a robot within this of its goal has arrived
CIRCLE_SIDES = 16  # sides of the polygon standing in for a circle
CIRCUMRADIUS = 1.0 / math.cos(math.pi / CIRCLE_SIDES)  # that polygon's circumradius per unit of the circle's radius
NEIGHBOR_DIST = 5.0  # m, agents farther than this are ignored
TIME_HORIZON = 2.0  # s, horizon of agent-agent avoidance
TIME_HORIZON_OBST = 1.0  # s, horizon of agent-obstacle avoidance
STALL_WINDOW = 5.0  # s without any robot moving STALL_MOVE ⇒ a fixed point: ORCA will never leave it
STALL_MOVE = 1e-3  # m
# default simulated time: this many times the longest robot's route (roadmap or straight) at v_max, at
# least 60 s — a crowd takes several times its free-space time (e-blocks-100: 6x), a fixed 60 s cut it off
TIME_PER_ROUTE = 8.0
STUCK_WINDOW = 20  # steps (2 s) ...
STUCK_MOVE = 0.05  # m moved in them, short of the goal: stuck (orca-bias sidesteps, see Unstick)
SIDESTEP = 10  # steps of a sidestep
MAKE_WAY = 1.5  # m: robots resting at their goals this close to a stuck one step away from it
MIN_TIME_LIMIT = 60.0


def obstacle_polygon(obstacle) -> np.ndarray:
    """Counter-clockwise vertices (K, 2), as RVO2 requires; a circle's polygon is circumscribed."""
    c = np.asarray(obstacle.center, float)
    if isinstance(obstacle, Circle):
        # apothem = radius ⇒ every edge is tangent to the circle and the polygon contains it
        ang = 2 * math.pi * np.arange(CIRCLE_SIDES) / CIRCLE_SIDES
        r = obstacle.radius / math.cos(math.pi / CIRCLE_SIDES)
        return c + r * np.stack([np.cos(ang), np.sin(ang)], axis=1)
    if isinstance(obstacle, Box):
        hx, hy = obstacle.size[0] / 2, obstacle.size[1] / 2
        local = np.array([[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]])
        cy, sy = math.cos(obstacle.yaw), math.sin(obstacle.yaw)
        return c + local @ np.array([[cy, sy], [-sy, cy]])  # rotation keeps the order counter-clockwise
    raise TypeError(f"unsupported obstacle {obstacle!r}")


PAIRS_PER_CHUNK = 1 << 20  # roadmap pairs tested against the interior raster at once


def _upper_rows(first: int, stop: int, k: int) -> tuple[np.ndarray, np.ndarray]:
    """(i, j) of rows first..stop−1 of the strict upper triangle of a k × k matrix, row-major."""
    rows = np.arange(first, stop)
    counts = np.maximum(k - 1 - rows, 0)
    i = np.repeat(rows, counts)
    return i, i + 1 + np.arange(len(i)) - np.repeat(np.cumsum(counts) - counts, counts)


class Roadmap:
    """Visibility roadmap around the obstacle polygons, with each goal's shortest-path distance."""

    def __init__(self, sim, polygons: list[np.ndarray], goals: np.ndarray, radius: float, field):
        self.sim, self.radius = sim, radius
        nodes = []
        for poly in polygons:
            prev, nxt = np.roll(poly, 1, axis=0), np.roll(poly, -1, axis=0)
            a = (poly - prev) / np.linalg.norm(poly - prev, axis=1)[:, None]
            b = (poly - nxt) / np.linalg.norm(poly - nxt, axis=1)[:, None]
            out = a + b  # outward bisector of a convex corner; |a + b| = 2 cos(interior angle / 2)
            half_cos = np.linalg.norm(out, axis=1) / 2
            out /= np.linalg.norm(out, axis=1)[:, None]
            # a point t along the bisector is t·sin(angle/2) from both edges: clear them by radius + 0.1 m
            nodes.append(poly + out * ((radius + 0.1) / np.sqrt(1 - half_cos**2))[:, None])
        nodes = np.concatenate(nodes) if nodes else np.zeros((0, 2))
        self.nodes = nodes[field.sdf(nodes) > radius] if len(nodes) else nodes
        pts = np.concatenate([self.nodes, goals])
        k = len(pts)
        graph = np.zeros((k, k))
        for i, j in self._candidate_pairs(pts, field):
            if self.visible(pts[i], pts[j]):
                graph[i, j] = graph[j, i] = np.linalg.norm(pts[i] - pts[j])
        # remaining path length from node m to goal g (inf where unreachable), (N, M)
        to_goal = shortest_path(graph, directed=False, indices=np.arange(len(self.nodes), k))
        self.dist = to_goal[:, : len(self.nodes)]

    def _candidate_pairs(self, pts: np.ndarray, field):
        """The pairs (i < j, i a node) RVO2 is asked about, in the order of the plain double loop:
        all but those whose segment certainly runs through an obstacle, both ends outside every
        polygon (interior_raster.py)."""
        nodes, k = len(self.nodes), len(pts)
        raster = InteriorRaster(field)
        # outside every polygon: a box's is the box, a circle's lies within (CIRCUMRADIUS − 1)·r of it
        top = float(field.circle_radii.max()) if len(field.circle_radii) else 0.0
        outside = field.sdf(pts) > (CIRCUMRADIUS - 1.0) * top + DEEP_M
        per_chunk = max(1, PAIRS_PER_CHUNK // max(k, 1))
        for a in range(0, nodes, per_chunk):  # rows a.. of the upper triangle, a chunk at a time
            i, j = _upper_rows(a, min(a + per_chunk, nodes), k)
            skip = raster.blocked(pts[i], pts[j]) & outside[i] & outside[j]
            yield from zip(i[~skip].tolist(), j[~skip].tolist())

    def visible(self, p, q) -> bool:
        return self.sim.query_visibility((float(p[0]), float(p[1])), (float(q[0]), float(q[1])), self.radius)

    def target(self, i: int, pos: np.ndarray, goal: np.ndarray) -> tuple[np.ndarray, float]:
        """Where robot i should head now, and its remaining path length to the goal."""
        if self.visible(pos, goal):
            return goal, float(np.linalg.norm(goal - pos))
        score = np.linalg.norm(self.nodes - pos, axis=1) + self.dist[i]
        for m in np.argsort(score):
            if not np.isfinite(score[m]):
                break
            if self.visible(pos, self.nodes[m]):
                return self.nodes[m], float(score[m])
        return goal, float(np.linalg.norm(goal - pos))  # boxed in: fall back to plain ORCA


class Unstick:
    """A robot short of its goal that has moved less than STUCK_MOVE in STUCK_WINDOW (pressed against a
    wall by a robot parked at its goal, or two robots head-on at a corner) sidesteps: its preferred
    velocity turns 90° for SIDESTEP steps, to the right first and alternating at each new episode; a
    robot resting at its goal within MAKE_WAY of it steps away from it meanwhile, then returns."""

    def __init__(self, n: int):
        self.until = np.zeros(n, int)
        self.sign = np.ones(n)
        self.count = 0

    def step(self, trace: list, goals: np.ndarray, pref: np.ndarray, v_max: float) -> np.ndarray:
        t, pos = len(trace), trace[-1]
        away = np.linalg.norm(goals - pos, axis=1) > GOAL_TOL
        if t > STUCK_WINDOW:
            moved = np.linalg.norm(pos - trace[-1 - STUCK_WINDOW], axis=1)
            new = (moved < STUCK_MOVE) & away & (self.until <= t)
            self.until[new] = t + SIDESTEP
            self.sign[new] *= -1
            self.count += int(new.sum())
        active = self.until > t
        if not active.any():
            return pref
        side = np.stack([pref[:, 1], -pref[:, 0]], axis=1) * -self.sign[:, None]  # first: clockwise
        out = np.where(active[:, None], side, pref)
        for i in np.flatnonzero(active):
            gap = pos - pos[i]
            dist = np.linalg.norm(gap, axis=1)
            near = ~away & (dist < MAKE_WAY) & (dist > 0)
            out[near] = 0.5 * v_max * gap[near] / dist[near, None]
        return out


class OrcaPlanner:
    """Plain ORCA. Options: `bias` (rad, clockwise rotation of the preferred velocity; 0 here),
    `bias_distance` (m, 1), `time_limit` (s of ORCA simulation; default max(60, 8 × the longest route /
    v_max)), `margin` (m added to the agent radius, 0.05), `roadmap` (follow the visibility roadmap
    around obstacles, true)."""

    name = "orca"
    default_bias = 0.0
    default_unstick = False

    def __init__(
        self,
        bias=None,
        time_limit=None,
        bias_distance=None,
        margin=None,
        roadmap=None,
        unstick=None,
        **options,
    ):
        reject_options(self.name, options)
        self.bias = number_option(self.name, "bias", bias, self.default_bias, -1.5, 1.5)
        self.time_limit = number_option(self.name, "time_limit", time_limit, None, DT, 3600.0)
        self.bias_distance = number_option(self.name, "bias_distance", bias_distance, 1.0, 0.0, 1e6)
        self.margin = number_option(self.name, "margin", margin, MARGIN, 0.0, 1.0)
        self.roadmap = bool_option(self.name, "roadmap", roadmap, True)
        self.unstick = bool_option(self.name, "unstick", unstick, self.default_unstick)

    def plan(self, scenario: Scenario, seed: int = 0, prior=None) -> Plan:
        # ORCA is deterministic and takes no randomness: `seed` is accepted for the protocol, unused.
        n = scenario.n_robots
        v_max = scenario.limits.v_max
        radius = scenario.robot_radius + self.margin
        sim = pyrvo.RVOSimulator(
            DT, NEIGHBOR_DIST, max(n - 1, 1), TIME_HORIZON, TIME_HORIZON_OBST, radius, v_max
        )
        for s in scenario.starts:
            sim.add_agent((float(s[0]), float(s[1])))
        polygons = [obstacle_polygon(o) for o in scenario.obstacles]
        for poly in polygons:
            sim.add_obstacle([tuple(map(float, v)) for v in poly])
        sim.process_obstacles()
        goals = scenario.goals
        roadmap = None
        if self.roadmap and polygons:
            roadmap = Roadmap(sim, polygons, goals, radius, scenario.obstacle_field)

        pos = scenario.starts.astype(float).copy()
        trace = [pos.copy()]
        if self.time_limit is None:
            routes = np.linalg.norm(goals - pos, axis=1)
            if roadmap is not None:
                routes = [roadmap.target(i, pos[i], goals[i])[1] for i in range(n)]
            time_limit = max(MIN_TIME_LIMIT, TIME_PER_ROUTE * float(np.max(routes)) / v_max)
        else:
            time_limit = self.time_limit
        steps = int(round(time_limit / DT))
        window = max(1, int(round(STALL_WINDOW / DT)))
        stop = "time_limit"
        unstick = Unstick(n) if self.unstick else None
        for _ in range(steps):
            if np.all(np.linalg.norm(goals - pos, axis=1) <= GOAL_TOL):
                stop = "reached"
                break
            if len(trace) > window and np.abs(pos - trace[-1 - window]).max() < STALL_MOVE:
                stop = "stalled"
                break
            pref = self._preferred(pos, goals, v_max, roadmap)
            if unstick is not None:
                pref = unstick.step(trace, goals, pref, v_max)
            for i in range(n):
                sim.set_agent_pref_velocity(i, (float(pref[i, 0]), float(pref[i, 1])))
            sim.do_step()
            pos = np.array([sim.get_agent_position(i).to_tuple() for i in range(n)], float)
            trace.append(pos.copy())
        else:
            if np.all(np.linalg.norm(goals - pos, axis=1) <= GOAL_TOL):
                stop = "reached"

        positions = np.stack(trace, axis=1)  # (N, T, 2)
        reached = stop == "reached"
        if reached:
            # end exactly on the goals (a step of at most GOAL_TOL): the plan's goal error is then 0
            positions = np.concatenate([positions, goals[:, None]], axis=1)
        final_err = np.linalg.norm(positions[:, -1] - goals, axis=1)
        info = {
            "planner": self.name,
            "bias_rad": self.bias,
            "reached": reached,
            "deadlock": not reached,
            "stop": stop,
            "orca_seconds": (len(trace) - 1) * DT,
            "time_limit_s": time_limit,
            "robots_at_goal": int((final_err <= GOAL_TOL).sum()),
            "agent_radius_m": radius,
            "roadmap_nodes": None if roadmap is None else len(roadmap.nodes),
            "sidesteps": None if unstick is None else int(unstick.count),
        }
        return Plan(positions=positions, dt=DT, info=info)

    def _preferred(self, pos: np.ndarray, goals: np.ndarray, v_max: float, roadmap) -> np.ndarray:
        """Preferred velocities (N, 2): toward the goal or roadmap node, rotated by `bias` while far."""
        if roadmap is None:
            target, remaining = goals, np.linalg.norm(goals - pos, axis=1)
        else:
            pairs = [roadmap.target(i, pos[i], goals[i]) for i in range(len(pos))]
            target, remaining = np.array([t for t, _ in pairs]), np.array([r for _, r in pairs])
        heading = target - pos
        # speed ≤ remaining/DT so a robot lands on its goal instead of overshooting and oscillating
        speed = np.minimum(v_max, remaining / DT)
        pref = heading / np.maximum(np.linalg.norm(heading, axis=1), 1e-12)[:, None] * speed[:, None]
        c, s = math.cos(-self.bias), math.sin(-self.bias)  # negative angle = clockwise ("keep right")
        rotated = np.stack([c * pref[:, 0] - s * pref[:, 1], s * pref[:, 0] + c * pref[:, 1]], axis=1)
        # bias only far from the goal, so it cannot make a robot circle its goal instead of arriving
        return np.where((remaining > self.bias_distance)[:, None], rotated, pref)


class OrcaBiasPlanner(OrcaPlanner):
    """ORCA with a 0.3 rad (≈ 17°) clockwise bias of the preferred velocity while far from the goal."""

    name = "orca-bias"
    default_bias = 0.3
    default_unstick = True
