"""Prioritised planning with space-time A* (Erdmann & Lozano-Pérez 1987; Silver 2005, "Cooperative
pathfinding"): the classic decoupled multi-robot baseline.

Robots are planned one at a time in a priority order (default: longest straight-line distance first;
`order="index"`: scenario order). Each runs a space-time A* (search.py) on the occupancy grid inflated
by robot radius + `inflate_margin`, one step of dt = resolution / v_max per move or wait, against a
reservation table (reservation.py) of the robots planned before it. All robots share one clock (the grid
dt) and are padded to the same length by waiting at their goals; the team's plan is then smoothed where
the clearances allow (smoothing.py).

Which priority order gives the shortest team plan depends on the map (Bennewitz, Burgard & Thrun 2002,
"Finding and optimizing solvable priority schemes"): six robots crossing one door both ways take
14.2-17.6 s of grid time over 100 orders, and the diffusion plans that follow them 1.42-2.33 x the bound
(docs/makespan.md, tenth session). So teams of up to ORDER_ROBOTS robots are planned in `orders` priority
orders — the distance order first, then permutations drawn from the seed. Among the distinct plans with
the fewest failed robots, the one the executor's default timing finishes first is kept (the grid
makespan ranks them only roughly), so the plan is never slower than the distance order's by that timing.
How many extra orders are tried is counted, not timed: together they may expand at most `order_budget`
search nodes (ORDER_BUDGET), and the order that would pass what is left stops there, is no candidate and
ends the search (info["order_stop"] "order_budget"; "orders" when all were tried). So the plan depends on
the scenario, the options and the seed only, on any machine that plans it within `time_limit`
(docs/maps.md, eleventh session: the CPU clock decided it before, at the time_limit deadline).

Each robot's search is first optimal (heuristic = exact distance on the inflated grid) within
`optimal_budget` expansions per cell of its independent path; a robot that needs more (a long wait in
traffic) is searched again with the heuristic weighted by `weight` (bounded-suboptimal weighted A*, far
fewer expansions: on the 100-robot four-blocks crossing 7.6 s instead of over 60 s of CPU).

Prioritised planning is not complete: a higher-priority robot ignores lower ones, so it may drive through
a lower robot's start while that one still waits there, or park across its only way in. Such a robot then
finds no path; the planner re-plans the whole team with the failed robots first (adaptive priorities,
the last-failed first), up to `restarts` times within `time_limit` CPU seconds, and keeps the attempt
with the fewest failures. A robot still without a path is not a crash: it waits at its start until every
routed robot has arrived, then follows its independent shortest path (possibly colliding), and is listed
in info["failed_robots"] with the reason in info["failure_reasons"]; info["stop"] says why the planner
stopped ("solved", "restarts", "time_limit").

`time_limit` stays the safety stop of the whole plan (CPU s: the first order's restarts, every search, the
extra orders); a plan it cut short says info["time_limit_hit"], and that is the one case in which the
plan depends on the machine's speed.
"""

from __future__ import annotations

import math
import re
import time
from dataclasses import dataclass, field
from functools import partial

import numpy as np

from planners.base import number_option, reject_options
from planners.data.astar import SQRT2, GridGraph, inflated_free
from planners.data.worlds import truncated_sdf_grid
from simplan.errors import UserError
from simplan.feasibility import MARGINS
from simplan.geometry import grid_shape
from simplan.limits import short
from simplan.plan import Plan, min_pairwise_distance
from simplan.scenario import Scenario
from simplan.timing import proven_makespan_s

from .reservation import Grid, ReservationTable, cell_of, refuse_oversized
from .search import SpaceTimeSearch
from .smoothing import fallback_path, smoothed

_ORDERS = ("distance", "index")
_GRID_MARGIN = 1.0  # m of free grid around starts, goals and obstacles: room to step aside
TIME_LIMIT = 60.0  # CPU seconds for all attempts together
RESTARTS = 8  # re-plans with the failed robots first
WEIGHT = 2.0  # heuristic weight of the second, bounded-suboptimal search of a robot
OPTIMAL_BUDGET = 10  # optimal-search expansions per cell of the robot's independent path
ORDERS = 16  # priority orders tried (the distance order and seeded permutations) for small teams
# ... and up to this many while every order tried leaves some robot unrouted (an unseen plus-shaped
# crossing, f-plus-1.4-4 seed 1: 15 orders, all with robot 3 boxed in; docs/maps.md, eleventh session)
ORDERS_IF_FAILING = 64
EXTRA_RESTARTS = 1  # re-plans of an extra priority order (the first order gets `restarts`)
# nodes the extra priority orders may expand together (their share of the plan's work, counted, not
# timed): above the most any map benchmark file spent (3.7 M, d-highway-30x3-12), and at ~190 k nodes per
# CPU s about a third of TIME_LIMIT, so a machine up to ~3 x slower still plans by the count, not the
# clock (docs/maps.md, eleventh session)
ORDER_BUDGET = 4_000_000
RUNNERS_UP = 4  # next-best priority orders listed in the plan's info (a diffusion prior samples around them)
# the options besides the order(s): the same search when a runner-up is re-planned in its own order
_SEARCH_OPTIONS = ("resolution", "margin", "inflate_margin", "max_steps", "max_expansions", "smooth", "time_limit",
                   "restarts", "weight", "optimal_budget")
ORDER_ROBOTS = 24  # larger teams plan the first order only: one pass costs seconds there (e-blocks-100 7.6 s)


@dataclass
class Attempt:
    """One pass over the team in one priority order."""

    order: list
    table: ReservationTable
    paths: dict = field(default_factory=dict)
    failed: list = field(default_factory=list)
    reasons: dict = field(default_factory=dict)
    expanded: dict = field(default_factory=dict)
    wall: dict = field(default_factory=dict)
    weighted: list = field(default_factory=list)  # robots routed by the weighted search
    out_of_time: bool = False
    over_budget: bool = False  # a search would have passed the attempt's expansion budget: not a plan


@dataclass
class OrderSearch:
    """What the priority orders' search found (PrioritizedAStarPlanner._order_search): `done` holds
    (rank, order index, attempt, why it stopped) per order kept as a candidate."""

    stop: str  # why no more orders: "orders", "order_budget", "time_limit", "one order"
    done: list = field(default_factory=list)
    tried: list = field(default_factory=list)  # failures per attempt, every order's
    expanded: int = 0  # nodes, every attempt's
    per_order: list = field(default_factory=list)  # nodes per order tried
    budget: int | None = None  # nodes the extra orders might expand (None: one order)


class PrioritizedAStarPlanner:
    """Options: `order` ("distance" | "index" | robot indices, highest priority first, e.g. "2-0-1"),
    `resolution` (m, 0.2), `margin` (m of inter-robot separation beyond 2·radius, 0.1), `inflate_margin`
    (m of obstacle clearance beyond the radius, 0.1), `max_steps` (arrival step limit per robot; default
    4× the longest independent path + 20), `max_expansions` (per robot and search, 300000), `smooth`
    (moving-average window in steps, 3; 1 = raw grid plan), `time_limit` (CPU s for the whole plan, 60),
    `restarts` (8), `weight` (of the second search's heuristic, 2; 1 = optimal searches only),
    `optimal_budget` (10; 0 = weighted search only), `orders` (priority orders tried: without `order`,
    ORDERS for teams of up to ORDER_ROBOTS robots, else 1; 1 = the first order only), `order_budget`
    (search nodes the extra orders may expand together, 4000000; 0 = the first order only)."""

    name = "prioritized-astar"

    def __init__(
        self,
        order: str | None = None,
        resolution=None,
        margin=None,
        inflate_margin=None,
        max_steps=None,
        max_expansions=None,
        smooth=None,
        time_limit=None,
        restarts=None,
        weight=None,
        optimal_budget=None,
        orders=None,
        order_budget=None,
        **options,
    ):
        reject_options(self.name, options, ("order", "orders", "order_budget", *_SEARCH_OPTIONS))
        self.order, self.order_default = _order_option(self.name, order), order is None
        opt = partial(number_option, self.name)
        self.resolution = opt("resolution", resolution, 0.2, 0.01, 2.0)
        self.margin = opt("margin", margin, MARGINS.baseline_robot, 0.0)
        self.inflate_margin = opt("inflate_margin", inflate_margin, MARGINS.baseline_obstacle, 0.0)
        self.max_steps = opt("max_steps", max_steps, None, 1, integer=True)
        self.max_expansions = opt("max_expansions", max_expansions, 300_000, 1, integer=True)
        self.smooth = opt("smooth", smooth, 3, 1, integer=True)
        self.time_limit = opt("time_limit", time_limit, TIME_LIMIT, 0.01)
        self.restarts = opt("restarts", restarts, RESTARTS, 0, integer=True)
        self.weight = opt("weight", weight, WEIGHT, 1.0, 10.0)
        self.optimal_budget = opt("optimal_budget", optimal_budget, OPTIMAL_BUDGET, 0, integer=True)
        self.orders = opt("orders", orders, None, 1, 1000, integer=True)
        self.order_budget = opt("order_budget", order_budget, ORDER_BUDGET, 0, integer=True)

    def plan(self, scenario: Scenario, seed: int = 0, prior=None) -> Plan:
        # deterministic for a seed (it draws the extra priority orders); no use for a prior
        t_begin = time.perf_counter()
        r, res = scenario.robot_radius, self.resolution
        n = scenario.n_robots
        lower, upper = scenario.bounds(margin=_GRID_MARGIN)
        # refused before anything is allocated: the padded grid, and the tables for the longest straight
        # crossing (a move covers at most √2 cells; the table grows from there on demand)
        hp, wp = (side + 2 for side in grid_shape(lower, upper, res))  # + Grid's blocked border ring
        straight = np.linalg.norm(scenario.goals - scenario.starts, axis=1)
        refuse_oversized(hp, wp, int(straight.max() / (SQRT2 * res)) + 2, res)
        inflate = r + self.inflate_margin
        sdf = truncated_sdf_grid(scenario.obstacle_field, lower, upper, res, cap=inflate + res)
        free = inflated_free(sdf.values, inflate)
        start_cells = [cell_of(sdf, p) for p in scenario.starts]
        goal_cells = [cell_of(sdf, p) for p in scenario.goals]
        for c in start_cells + goal_cells:
            free[c] = True  # the exact point is validated clear; its cell centre is ≤ res/√2 from it
        grid = Grid(sdf, free)
        graph = GridGraph(free)

        # independent shortest paths: the heuristic (backward Dijkstra from each goal) and the fallback
        heuristics, independent = [], []
        for i in range(n):
            dist, pred = graph.search(goal_cells[i])
            heuristics.append(np.pad(dist, 1, constant_values=np.inf).ravel().tolist())
            cells = graph.path(dist, pred, start_cells[i])  # goal → start
            independent.append(None if cells is None else cells[::-1])
        longest = max((len(c) for c in independent if c is not None), default=2)
        max_steps = self.max_steps or 4 * longest + 20

        separation = 2 * r + self.margin
        if isinstance(self.order, tuple):
            if sorted(self.order) != list(range(n)):
                raise UserError(f"planner '{self.name}': option 'order' must list each of the {n} robots once, got {self.order}")
            first = list(self.order)
        else:
            first = list(range(n)) if self.order == "index" else sorted(range(n), key=lambda i: -straight[i])
        # largest relative displacement in one step: a diagonal move between cell centres against a
        # reserved step that may also join exact points (≤ res/√2 off their cells) at both ends
        step = SQRT2 * res + 2 * SQRT2 * res
        radius = math.sqrt(separation**2 + step**2 / 16)
        budgets = [self.optimal_budget * len(c) if c is not None else 0 for c in independent]
        robots = Robots(scenario, list(zip(start_cells, goal_cells)), heuristics, budgets, longest)
        search = partial(self._attempt, robots, grid, radius, separation, max_steps)
        deadline = time.process_time() + self.time_limit
        dt = res / scenario.limits.v_max
        # an order the user names is kept; the default one is the first of several for small teams, and
        # goes on drawing (new orders only) while every order so far leaves a robot unrouted
        several = self.orders is None and self.order_default and n <= ORDER_ROBOTS
        orders = ORDERS if several else (self.orders or 1)
        found = self._order_search(search, first, seed, deadline, orders, ORDERS_IF_FAILING if several else orders)
        done, tried, expanded_all = found.done, found.tried, found.expanded
        assemble = partial(self._assemble, scenario, grid, independent)
        # Among the orders with the fewest failures (distinct grid plans), the one whose smoothed plan the
        # executor's default timing finishes first: the grid makespan ranks them only roughly (diagonal
        # steps, waits), and the first order's plan stays a candidate, so the timed plan is never slower
        # than the distance order's. One order (or one grid plan): no timing at all.
        fewest = min(rank[0] for rank, *_ in done)
        distinct = {}
        for rank, k, attempt, stop_k in sorted(done, key=lambda d: (d[0], d[1])):
            if rank[0] == fewest:
                distinct.setdefault(rank, (k, attempt, stop_k))
        timed, assembled = {}, {}
        if len(distinct) > 1:
            for rank, (_, attempt, _) in distinct.items():
                assembled[rank] = assemble(attempt)
                timed[rank] = proven_makespan_s(Plan(assembled[rank][1], dt), scenario.limits, timing="robots")
        ordered = sorted(distinct, key=lambda rank: (timed.get(rank, 0.0), rank))
        _, best, stop = distinct[ordered[0]]
        # the next-best plans, and the first order's whatever its rank (planners/diffusion samples around them)
        runners_up = [
            {"priority": [int(i) for i in distinct[rank][1].order], "grid_makespan_s": rank[1] * dt,
             "arrival_steps_sum": rank[2], "timed_makespan_s": timed.get(rank), "first_order": distinct[rank][0] == 0}
            for j, rank in enumerate(ordered[1:]) if j < RUNNERS_UP or distinct[rank][0] == 0
        ]
        order, failed = best.order, sorted(best.failed)
        expanded, wall = best.expanded, best.wall
        paths, positions, window = assembled.get(ordered[0]) or assemble(best)
        arrival = [int(len(p) - 1) for p in paths]
        dmin = min_pairwise_distance(positions)[0]
        info = {
            "planner": self.name,
            "order": self.order,
            "priority": [int(i) for i in order],
            "resolution_m": res,
            "grid_dt_s": dt,
            "separation_m": separation,
            "max_steps": max_steps,
            "failed_robots": failed,
            "failure_reasons": {str(i): best.reasons[i] for i in failed},
            "attempts": len(tried),
            "priority_orders_tried": len(done),
            # why no more orders were tried: "orders" (all of them), "order_budget" (the next one would
            # have passed the extra orders' expansion budget), "time_limit", "one order"
            "order_stop": found.stop,
            "order_budget": found.budget,  # nodes the extra orders might expand (None: one order)
            "order_expansions": found.per_order,  # per order tried, the first first (the last may be over budget)
            # the CPU time_limit stopped a search: the only case in which the plan depends on the clock
            "time_limit_hit": any(s == "time_limit" for *_, s in done) or found.stop == "time_limit",
            "timed_makespan_s": timed.get(ordered[0]),
            "runners_up": runners_up,
            # what re-plans one of the runners-up in its order (priors.runner_up_priors)
            "options": {name: getattr(self, name) for name in _SEARCH_OPTIONS},
            "failed_per_attempt": tried,
            "stop": stop,
            "arrival_steps": arrival,
            "grid_makespan_s": max(arrival) * dt,
            "smooth_window": window,
            "expanded_nodes": [int(expanded[i]) for i in range(n)],
            "expanded_total": int(sum(expanded.values())),
            "weighted_search_robots": sorted(best.weighted),
            "expanded_all_attempts": int(expanded_all),
            "robot_wall_s": [round(wall[i], 4) for i in range(n)],
            "wall_s": round(time.perf_counter() - t_begin, 4),
            "min_robot_distance_m": float(dmin) if math.isfinite(dmin) else None,
        }
        return Plan(positions=positions, dt=dt, info=info)

    def _assemble(self, scenario, grid, independent, attempt: Attempt):
        """An attempt's grid paths (robots without one wait until every routed robot has arrived, then
        drive their independent grid path), the smoothed positions (N, T, 2) and the smoothing window."""
        paths = [attempt.paths.get(i) for i in range(scenario.n_robots)]
        for i in attempt.failed:
            paths[i] = fallback_path(scenario, i, grid, independent[i], attempt.table.last_move())
        length = max(len(p) for p in paths)
        raw = np.stack([np.concatenate([p, np.repeat(p[-1:], length - len(p), 0)]) for p in paths])
        positions, window = smoothed(raw, scenario, self.smooth, self.margin, self.inflate_margin)
        return paths, positions, window

    def _order_search(self, search, first, seed, deadline, orders: int, most: int) -> OrderSearch:
        """The attempts of the priority orders: `first` (its own restarts), then permutations drawn from
        `seed` up to `orders`, and past that up to `most` new ones while every order tried leaves a
        robot unrouted. Extra orders share the order_budget's nodes; the CPU deadline stops them too."""
        rng, n = np.random.default_rng(seed), len(first)
        out = OrderSearch(stop="orders" if orders > 1 else "one order")
        seen, left = {tuple(first)}, None
        for k in range(most):
            fewest = min((len(d[2].failed) for d in out.done), default=None)
            if k >= orders and fewest == 0:
                break
            base = first if k == 0 else [int(i) for i in rng.permutation(n)]
            if k and base == first or (k >= orders and tuple(base) in seen):
                continue
            seen.add(tuple(base))
            if k and time.process_time() > deadline:
                out.stop = "time_limit"
                break
            # an extra order is a sample: one re-plan at most, each attempt stopped at the failure that
            # outranks it (b-corridor-1.6x3-8: 36 full attempts, 10.6 s, before; docs/makespan.md), or
            # where it would pass the expansions left of the extra orders' budget (then no candidate)
            if k == 0:
                candidate, stop_k, expanded = self._restarts(search, base, deadline, out.tried, self.restarts)
                out.budget = left = self.order_budget if orders > 1 else None
            else:
                extra = partial(search, max_failures=fewest)
                candidate, stop_k, expanded = self._restarts(extra, base, deadline, out.tried, EXTRA_RESTARTS, left)
                left -= expanded
            out.expanded += expanded
            out.per_order.append(int(expanded))
            if stop_k == "order_budget":
                out.stop = "order_budget"
                break
            out.done.append((_rank(candidate), k, candidate, stop_k))
            if stop_k == "time_limit":
                out.stop = "time_limit"
                break
        return out

    def _restarts(self, search, order, deadline, tried: list, restarts: int, budget=math.inf) -> tuple[Attempt, str, int]:
        """Attempts from one priority order, re-planned with the failed robots first (adaptive priorities)
        until every robot is routed, `restarts` re-plans are spent or the CPU deadline passes: the attempt
        with the fewest failures, why it stopped, the nodes expanded. `tried` gets each attempt's failures.
        budget: nodes all its attempts may expand; an attempt that would pass it stops there, and the
        order is "order_budget" (no attempt of it is then a candidate: the order search ends)."""
        best, expanded_all = None, 0
        for _ in range(restarts + 1):
            attempt = search(order, deadline, budget=budget - expanded_all)
            tried.append(len(attempt.failed))
            expanded_all += sum(attempt.expanded.values())
            if attempt.over_budget:
                return best, "order_budget", expanded_all
            if best is None or len(attempt.failed) < len(best.failed):
                best = attempt
            if not attempt.failed:
                return best, "solved", expanded_all
            if attempt.out_of_time or time.process_time() > deadline:
                return best, "time_limit", expanded_all
            # the robots that found no path first (last-failed first); those left unsearched keep their place
            searched = [i for i in attempt.failed if attempt.reasons[i] != "outranked"]
            order = searched[::-1] + [i for i in attempt.order if i not in searched]
        return best, "restarts", expanded_all

    def _attempt(
        self, robots: Robots, grid, radius, separation, max_steps, order, deadline, max_failures=None,
        budget=math.inf,
    ) -> Attempt:
        """Plan the robots one by one in `order` against the reservations of those routed before; a
        robot that finds no path is left out of the table (it is routed first in the next attempt).
        max_failures: stop once more robots than this have failed (the rest are listed as failed,
        "outranked", unsearched): an extra priority order that fails more than the best one cannot win.
        budget: nodes the whole attempt may expand; a search that would pass it stops the attempt
        (`over_budget`: not a plan)."""
        # room for a typical team's plan; the table grows (doubling) when a plan is longer
        table = ReservationTable(grid, radius, capacity=min(max_steps, robots.longest) + 22)
        out = Attempt(order=list(order), table=table)
        sc = robots.scenario
        spent = 0
        for k, i in enumerate(order):
            if time.process_time() > deadline:  # the rest are not searched at all
                out.out_of_time = True
                for j in order[k:]:
                    out.failed.append(j)
                    out.reasons[j], out.expanded[j], out.wall[j] = "time_limit", 0, 0.0
                break
            t0 = time.perf_counter()
            ctx = SpaceTimeSearch(grid, table, sc.starts[i], sc.goals[i], *robots.cells[i])
            run = partial(ctx.run, separation=separation, max_steps=max_steps, deadline=deadline)
            path, out.expanded[i] = None, 0
            cap = self.max_expansions
            left = budget - spent  # of the attempt's budget: a search that would pass it stops there
            if self.weight == 1 or robots.budgets[i]:  # optimal first, within its budget
                limit = cap if self.weight == 1 else min(cap, robots.budgets[i])
                path, out.expanded[i] = run(robots.heuristics[i], max_expansions=min(limit, left))
                out.over_budget = path is None and limit > left and ctx.failure == "max_expansions"
            if path is None and not out.over_budget and self.weight > 1 and ctx.failure in (None, "max_expansions"):
                left -= out.expanded[i]
                path, more = run(robots.weighted(i, self.weight), max_expansions=min(cap, left))
                out.expanded[i] += more
                out.weighted.append(i)
                out.over_budget = path is None and cap > left and ctx.failure == "max_expansions"
            spent += out.expanded[i]
            out.wall[i] = time.perf_counter() - t0
            if out.over_budget:
                break
            if path is None:
                out.failed.append(i)
                out.reasons[i] = ctx.failure
                if max_failures is not None and len(out.failed) > max_failures:
                    for j in order[k + 1 :]:
                        out.failed.append(j)
                        out.reasons[j], out.expanded[j], out.wall[j] = "outranked", 0, 0.0
                    break
                continue
            out.paths[i] = path
            table.reserve(path)
        return out


def _order_option(planner: str, order) -> str | tuple:
    """'distance' | 'index' | a priority order: robot indices, highest priority first (a sequence, or a
    string of indices separated by '-', ',', '/' or spaces: the bench's option lists use commas, so
    `prioritized-astar:order=2-0-1` there); checked against the team when a scenario is planned."""
    if order is None:
        return "distance"
    if isinstance(order, str) and order.strip().lower() in _ORDERS:
        return order.strip().lower()
    items = re.split(r"[,/\s-]+", order.strip()) if isinstance(order, str) else order
    try:
        indices = tuple(int(str(i).strip()) for i in items)
    except (TypeError, ValueError):
        indices = ()
    if not indices:
        raise UserError(f"planner '{planner}': option 'order' must be one of {_ORDERS} or robot indices like 2-0-1, got {short(order)}")
    return indices


def _rank(attempt: Attempt) -> tuple:
    """Fewest failed robots, then the shortest grid makespan, then the smallest sum of arrival steps."""
    arrivals = [len(p) - 1 for p in attempt.paths.values()]
    return len(attempt.failed), max(arrivals, default=0), sum(arrivals)


@dataclass
class Robots:
    """Per robot, fixed over the attempts: grid cells, heuristic (and its weighted copy, made when
    first needed), optimal-search budget."""

    scenario: Scenario
    cells: list
    heuristics: list
    budgets: list
    longest: int  # cells of the longest independent path
    _weighted: dict = field(default_factory=dict)

    def weighted(self, i: int, weight: float) -> list:
        if i not in self._weighted:
            self._weighted[i] = [weight * x for x in self.heuristics[i]]
        return self._weighted[i]
