"""Which sampled candidate the diffusion planner hands on (planner.py): the exact plan check first, then
the shortest timing when the time polish runs; fallbacks for a batch where nothing passes."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from simplan.feasibility import check_plan

GOAL_TOL_M = 0.05  # a prior plan handed on as it is must end this close to every goal


class Choice(NamedTuple):
    """choose's pick; `feasible` says whether it passed the exact check (only then is it polished)."""

    label: str  # 'refined k', 'raw k', 'repaired k', 'prior' (→ info['chosen_candidate'])
    positions: np.ndarray
    dt: float
    checks: dict  # the exact checks made, by kind
    feasible: bool
    rank: float | None = None  # rank(positions) when choose computed it (the polish reuses it)


def choose(teams, raws, prior, scenario, dt, repair=None, rank=None):
    """The plan to hand on: the best refined candidate that passes the exact check (shortest longest
    path, then mean length; the smallest rank(team) when given, e.g. the team-timed makespan); else the
    best raw sample that passes (the refine is a local solve that can trade one hinge against another: on 3-lane highways raw samples passed and refined ones sat 4–13 cm
    in a divider's margin); else the least-bad refined candidate refined once more (`repair`: the first
    solve stops at its iteration limit, a crowd of 100 a few mm inside the hard hinges); else the
    prior's own plan if it passes (diffusion then adds nothing, and `chosen_candidate` says 'prior');
    else the candidate with the fewest violations.
    Returns a Choice: its label, positions, dt, the checks by kind and whether the pick passed."""
    checks = {"refined": [check_plan(team, scenario, dt) for team in teams]}
    lengths = [np.linalg.norm(np.diff(team, axis=1), axis=-1).sum(1) for team in teams]
    order = sorted(range(len(teams)), key=lambda k: (lengths[k].max(), lengths[k].mean()))
    passed = [k for k in order if checks["refined"][k]["feasible"]]
    if passed and rank is not None and len(passed) > 1:
        ranks = {k: rank(teams[k]) for k in passed}
        k = min(passed, key=ranks.__getitem__)
        return Choice(f"refined {k}", teams[k], dt, checks, True, ranks[k])
    if passed:
        return Choice(f"refined {passed[0]}", teams[passed[0]], dt, checks, True)
    if raws is not None:
        checks["raw"] = [check_plan(raw, scenario, dt) for raw in raws]
        for k in order:
            if checks["raw"][k]["feasible"]:
                return Choice(f"raw {k}", raws[k], dt, checks, True)
    best = min(order, key=lambda k: _badness(checks["refined"][k]))
    if repair is not None:
        repaired = repair(teams[best])
        checks["repaired"] = [check_plan(repaired, scenario, dt)]
        if checks["repaired"][0]["feasible"]:
            return Choice(f"repaired {best}", repaired, dt, checks, True)
        if _badness(checks["repaired"][0]) < _badness(checks["refined"][best]):
            teams = teams.copy()
            teams[best] = repaired
    source = getattr(prior, "plan", None)
    at_goals = source is not None and np.allclose(source.positions[:, -1], scenario.goals, atol=GOAL_TOL_M)
    if at_goals and source.positions.shape[0] == scenario.n_robots:
        checks["prior"] = [check_plan(source.positions, scenario, source.dt)]
        if checks["prior"][0]["feasible"]:
            return Choice("prior", np.asarray(source.positions, float), float(source.dt), checks, True)
    return Choice(f"refined {best}", teams[best], dt, checks, False)


def _badness(check: dict) -> tuple:
    return check["violation_count"], check["worst_robot_depth_m"] + check["worst_obstacle_depth_m"]


def violation_summary(check: dict) -> dict:
    return {
        "violations": check["violation_count"],
        "worst_robot_depth_m": round(check["worst_robot_depth_m"], 4),
        "worst_obstacle_depth_m": round(check["worst_obstacle_depth_m"], 4),
    }
