"""Lower bounds on what any profile of the per-robot search (robots.py) can do, found without building
one: the cruise time from an arc length to a path's end (no profile of the search runs faster than its
stretches' cruise rates), and chain_bounds, each robot's finish carried back along the chains of
precedence constraints. time_robots gives up at once where one of them passes the clock to beat."""

from __future__ import annotations

import math

import numpy as np

from simplan.timing.paths import RobotPath


def cruise_time_to_go(path: RobotPath, s):
    """Seconds from arc length(s) s to the path's end at each stretch's cruise rate: a lower bound for
    every profile of the search (their rates stay at or below these). A robot that does not move (no
    stretches: a leader whose plan holds it within 0.1 mm) has nothing to go."""
    if not path.lims:
        return np.zeros(np.shape(s))
    e, rates = path.edges, np.array([lim[0] for lim in path.lims])
    after = np.r_[np.cumsum((np.diff(e) / rates)[::-1])[::-1], 0.0]  # from each edge to the end
    k = np.clip(np.searchsorted(e, s, side="right") - 1, 0, len(rates) - 1)
    return after[k + 1] + np.maximum(e[k + 1] - s, 0.0) / rates[k]


# chain_bounds' rounds: each carries the bound one more leader back along the chains of constraints
# (2.4 ms a round on a 100-robot crowd's 330 k constraints; where it ended the search, e-blocks-100
# prioritized-astar, at round 10). Fewer rounds give a weaker bound, never a wrong one.
CHAIN_ROUNDS = 32


def chain_bounds(paths, fol, thr, lead, lead_s, lead_time, rest, led, eps, give_up_s=math.inf, rounds=CHAIN_ROUNDS):
    """(N,) lower bounds on when each robot can finish in a search whose constraints (fol, thr, lead,
    lead_s, time_robots' arrays) all hold, found before any profile is built (−inf: a robot that
    follows nobody; on a crowd the first sweep alone costs over a thousand profiles). A robot reaches
    a point no earlier than its free profile does, nor, for each of its thresholds at or before the
    point, than its leader's lower bound at the lead point − eps (the search's slack and its reach
    sampling) + the cruise time from the threshold to the point (no profile of the search runs faster
    than its free profile or its stretches' cruise rates: lead_time holds the free profiles' times at
    the lead points, rest the cruise times from each threshold to the end). Each round carries the
    bound one leader further back; bounds only grow, so every round's are valid. Stops once a bound
    passes give_up_s or (give_up_s finite) once the rounds left could not reach it at twice the last
    round's growth. tests/test_timing_search_repairs.py checks them against settled searches' profiles."""
    m, n = len(fol), len(paths)
    out = np.full(n, -np.inf)
    if m == 0:
        return out
    ttg_lead = np.zeros(m)  # cruise time from each lead point to its leader's end
    for i, k in enumerate(led):
        if len(k):
            ttg_lead[k] = cruise_time_to_go(paths[i], lead_s[k])
    span = 2.0 * float(max(thr.max(), lead_s.max())) + 1.0
    keys = fol * span + thr  # (exact: arc lengths ≥ 0 and < span/2, robots' keys span apart)
    order = np.argsort(keys, kind="stable")  # each robot's thresholds in arc-length order
    f_sorted, keys = fol[order], keys[order]
    # per constraint: the leader's last threshold at or before the lead point (its sorted position)
    pos = np.searchsorted(keys, lead * span + lead_s, side="right") - 1
    has = (pos >= 0) & (f_sorted[np.maximum(pos, 0)] == lead)
    pos = np.maximum(pos, 0)
    last = np.searchsorted(f_sorted, np.arange(n), side="right") - 1  # each robot's last threshold
    robots = np.flatnonzero((last >= 0) & (f_sorted[np.maximum(last, 0)] == np.arange(n)))
    best = np.full(m, -np.inf)  # per sorted threshold: the largest finish bound via it or one before
    top = -np.inf
    for _round in range(rounds):
        at_lead = np.where(has, np.maximum(lead_time, best[pos] - ttg_lead), lead_time)
        via = (at_lead - eps + rest)[order]
        offset = f_sorted * (2.0 * float(np.abs(via).max()) + 10.0)  # one running maximum per robot
        new = np.maximum(best, np.maximum.accumulate(via + offset) - offset)
        out[robots] = new[last[robots]]
        now = float(out[robots].max())
        if now > give_up_s or np.array_equal(new, best):
            break
        if np.isfinite(give_up_s) and now + 2 * (now - top) * (rounds - 1 - _round) < give_up_s:
            break
        top, best = now, new
    return out
