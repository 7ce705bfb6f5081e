"""The order of passage re-chosen where robots' limits differ (a weakened robot in a closed loop).

A plan is made on one clock for every robot, so where a robot has been weakened since, the plan still has
it pass each shared region when a robot of the full limits would: often first, with the robots behind it
queued (robots.py keeps the plan's order as precedence). Here each *zone* of a pair of robots of
different limits (a connected set of their close sample pairs in the pair's coordination grid, gi × gj:
one shared region, passed once) is looked at on its own: where, with each robot alone on its path (its
free profile, at its own limits and from its current velocity), one would reach each of its samples of
the zone at least REORDER_MARGIN_S before the other reaches the sample it is close to there, every close
pair of the zone is oriented that way round (the first passes, the other follows: the flipped order
costs neither a wait at their own paces). A robot in the zone at its first sample cannot wait before
it, so is never the one to follow; one parked at its end in the zone is passed there, so goes first only
where the other's samples there keep the proof's clearance from it. Zones of two robots of the same
limits keep the plan's order, as every plan does where limits are equal.

Nothing here is trusted either: the re-ordered precedence is timed by the same search and proven like the
plan's own, and simplan.timing.time_plan keeps whichever proven result finishes its robots sooner in all.
A flip can close a cycle with other zones; the search then gives up and the plan's order stands.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from simplan.timing.meetings import Meetings

# s: the faster robot alone must leave a zone this long before the slower one alone reaches it
REORDER_MARGIN_S = 0.5


class Passages(NamedTuple):
    """Close sample pairs already oriented: leader `lead` at grid index lead_g passes first, follower
    `fol` at fol_g waits (meetings.precedence_arrays takes them as they are)."""

    lead: np.ndarray
    lead_g: np.ndarray
    fol: np.ndarray
    fol_g: np.ndarray


def zones(meetings: Meetings, g: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(ri, gi, rj, gj, zone): the Meetings with ri < rj, each labelled with its zone (8-connected
    components of the (gi, gj) cells of one robot pair; same-time pairs included)."""
    ri, gi, rj, gj = (np.asarray(x, np.int64) for x in meetings)
    swap = ri > rj
    ri, rj = np.where(swap, rj, ri), np.where(swap, ri, rj)
    gi, gj = np.where(swap, gj, gi), np.where(swap, gi, gj)
    if len(ri) == 0:
        return ri, gi, rj, gj, np.zeros(0, np.int64)
    pair = ri * (int(rj.max()) + 1) + rj
    key = (pair * g + gi) * g + gj
    order = np.argsort(key, kind="stable")
    ri, gi, rj, gj, pair, key = ri[order], gi[order], rj[order], gj[order], pair[order], key[order]
    rows, cols = [], []
    for di, dj in ((0, 1), (1, -1), (1, 0), (1, 1)):  # half the 8 neighbours: each edge once
        ni, nj = gi + di, gj + dj
        inside = (ni >= 0) & (ni < g) & (nj >= 0) & (nj < g)
        nk = (pair * g + ni) * g + nj
        at = np.minimum(np.searchsorted(key, nk), len(key) - 1)
        hit = inside & (key[at] == nk)
        rows.append(np.flatnonzero(hit))
        cols.append(at[hit])
    r, c = np.concatenate(rows), np.concatenate(cols)
    graph = coo_matrix((np.ones(len(r)), (r, c)), shape=(len(key), len(key)))
    _, zone = connected_components(graph, directed=False)
    return ri, gi, rj, gj, zone.astype(np.int64)


def reordered(meetings: Meetings, grid_positions: np.ndarray, s_grid: np.ndarray, reach, v_max: np.ndarray,
              clear_m: float, most: int | None = None, margin_s: float = REORDER_MARGIN_S) -> tuple[Passages, int]:  # fmt: skip
    """(Passages, zones whose flip pays): the plan's order (leader = earlier plan time, same-time pairs
    dropped) but for the zones flipped, all of whose pairs are kept (module docstring). grid_positions: (N, G, 2)
    the plan samples the meetings are of; s_grid: (N, G) each robot's arc length there; reach(robot, s):
    when that robot alone on its path first reaches the arc lengths s (an array; None for a robot that
    does not move); v_max: (N,) each robot's speed limit; clear_m: how far apart a robot parked at its
    end in a zone and the other passing it must stay; most: flip at most this many of the zones whose
    flip pays, those whose flip shortens the longest wait most (None: every one)."""
    g = grid_positions.shape[1]
    ri, gi, rj, gj, zone = zones(meetings, g)
    i_leads = gi < gj  # the plan's order, pair by pair (same-time pairs: dropped below)
    keep = gi != gj
    flips = []  # (how much shorter the longest wait, who goes first, the zone's pairs)
    if len(ri):
        order = np.argsort(zone, kind="stable")
        starts = np.r_[0, np.flatnonzero(np.diff(zone[order])) + 1]
        for idx in np.split(order, starts[1:]):
            a, b = int(ri[idx[0]]), int(rj[idx[0]])
            if v_max[a] == v_max[b]:
                continue
            ta, tb = reach(a, s_grid[a, gi[idx]]), reach(b, s_grid[b, gj[idx]])
            if ta is None or tb is None:
                continue
            plan_a = i_leads[idx]
            off = gi[idx] != gj[idx]
            # the longest wait at their own paces: the plan's order (off the diagonal), a first, b first
            plan_wait = _wait(np.where(plan_a, tb - ta, ta - tb)[off], margin_s)
            best, best_wait = None, plan_wait - margin_s
            for first_a in (True, False):
                first, then = (a, b) if first_a else (b, a)
                first_g, then_g = (gi[idx], gj[idx]) if first_a else (gj[idx], gi[idx])
                if then_g.min() == 0:  # the one to follow is in the zone at its start: it cannot wait before it
                    continue
                end = first_g == g - 1  # the first one parked at its end in the zone: passed there clear of it
                if end.any() and np.linalg.norm(grid_positions[then, then_g[end]] - grid_positions[first, -1], axis=-1).min() < clear_m:
                    continue
                wait = _wait(tb - ta if first_a else ta - tb, margin_s)
                if wait < best_wait:
                    best, best_wait = first_a, wait
            if best is not None and np.any(plan_a[off] != best):
                flips.append((plan_wait - best_wait, best, idx))
    flips.sort(key=lambda f: -f[0])
    for _, best, idx in flips[:most]:
        # (same-time pairs kept too: the plan's own clock no longer holds the two apart there)
        i_leads[idx], keep[idx] = best, True
    i_leads = i_leads[keep]
    ri, gi, rj, gj = ri[keep], gi[keep], rj[keep], gj[keep]
    return (
        Passages(np.where(i_leads, ri, rj), np.where(i_leads, gi, gj), np.where(i_leads, rj, ri), np.where(i_leads, gj, gi)),
        len(flips),
    )


def _wait(follower_late: np.ndarray, margin_s: float) -> float:
    """The longest wait of a follower that must reach each of its samples margin_s after its leader
    reaches the sample it is close to, from how much later it reaches them alone (its time − the
    leader's, per close pair)."""
    return float(np.max(margin_s - follower_late, initial=0.0).clip(0.0))
