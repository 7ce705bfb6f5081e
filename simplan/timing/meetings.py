"""Where robots of a plan meet, and the precedence constraints that keep their order (robots.py's module
docstring, step 2): the close sample pairs on the plan-time grid (close_pairs, the plain computation),
the record constraints and each robot's last meeting found without listing them (meeting_records), and
the constraints as arc lengths (precedence_arrays), which the per-robot search (robots.time_robots), the
release timing (release.py) and the groups and online timings read."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from scipy.spatial import cKDTree

from simplan.errors import UserError
from simplan.timing.paths import RobotPath
from simplan.timing.phase import bounding_circles


class Meetings(NamedTuple):
    """Pairs of plan samples of two different robots closer than the interaction distance: robot ri
    at grid index gi and robot rj at grid index gj (each pair once)."""

    ri: np.ndarray
    gi: np.ndarray
    rj: np.ndarray
    gj: np.ndarray


# close_pairs lists at most this many sample pairs, one robot's own included (~50 bytes each at the peak;
# e-blocks-100 orca-bias's plan makes 208 M, 102 M of two robots): two robots of 20 000 waypoints 0.001 s
# apart made 720 M and ran out of memory (one robot alone makes none: it meets nobody)
PAIRS_MAX = 250_000_000


def close_pairs(grid_positions: np.ndarray, distance: float) -> Meetings:
    """The Meetings of plan samples (N, G, 2) closer than `distance` (one k-d tree over all samples;
    pairs of one robot's own samples are dropped here, once, for every user). UserError where the
    tree would list more than PAIRS_MAX pairs (counted first, without listing them)."""
    n, g, _ = grid_positions.shape
    if n < 2:  # (no two robots: no meeting, and nothing to list)
        return Meetings(*(np.zeros(0, np.int64) for _ in range(4)))
    tree = cKDTree(grid_positions.reshape(-1, 2))
    count = (int(tree.count_neighbors(tree, distance)) - n * g) // 2  # (each pair twice, each point itself)
    if count > PAIRS_MAX:
        raise UserError(
            f"the plan's {n} × {g} samples make {count:,} close pairs, more than the {PAIRS_MAX:,} the groups and "
            "online timings list: use the default timing (robots), or a coarser plan"
        )
    flat = tree.query_pairs(distance, output_type="ndarray")
    ri, gi = np.divmod(flat[:, 0], g)
    rj, gj = np.divmod(flat[:, 1], g)
    cross = ri != rj
    return Meetings(ri[cross], gi[cross], rj[cross], gj[cross])


class Constraints(NamedTuple):
    """Precedence constraints as arrays, one entry each: follower j may not reach arc length thr before
    leader i has reached lead_s; sorted by follower (then leader, then the follower's plan time)."""

    fol: np.ndarray
    thr: np.ndarray
    lead: np.ndarray
    lead_s: np.ndarray


class Records(NamedTuple):
    """What the default chain reads off the Meetings, found without listing them (meeting_records):
    the precedence records as grid indices (follower, its index, leader, its index), in
    precedence_arrays' order, and each robot's last meeting (the largest min(gi, gj) over its
    Meetings; −1: it meets nobody), all release_points needs."""

    fol: np.ndarray
    fol_g: np.ndarray
    lead: np.ndarray
    lead_g: np.ndarray
    last: np.ndarray


# Samples per chunk of meeting_records: the power of two that covers the interaction distance at the
# largest grid step, within these bounds (measured, chunks of 2-16: on straight swap-100, distance/step
# 2, 4 is fastest, 8 1.1x slower; on the e-blocks-100 crowds, with the loop testing leader samples one
# by one: orca-bias distance/step 13, chunks of 8/10/12/14/16 cost 0.41/0.38/0.36/0.35/0.33 s,
# prioritized-astar (11) and diffusion (8) 0.12 s at all of them)
CHUNKS = (4, 16)
# ... except on dense plans (distance/step over DENSE_FROM: every cached plan has at most 56): there
# chunks of 16 samples each have distance/(16·step) of their own robot's chunks within the distance, and
# the k-d tree lists all those pairs before they are dropped (a 2-robot plan of 100 000 waypoints 0.001 s
# apart: 1.2 GB). Chunks of want/8 samples (a power of two, at most DENSE_CHUNK_MAX) keep that to ~8.
DENSE_FROM = 128
DENSE_CHUNK_MAX = 1024
_GROUPS_PER_PASS = 8192  # groups per pass of the loop at chunks of 8 (× 64 / chunk² at others): small temporaries


def meeting_records(grid_positions: np.ndarray, distance: float, chunk: int | None = None) -> Records:
    """The Records of close_pairs(grid_positions, distance), at a cost that follows the records
    rather than the pairs (on a crowd: 0.33 M records of 19 M pairs).

    Why it can: for one (follower j, leader i) pair, (b, a) is a record exactly when b = first(a), the
    first follower sample after a within the distance of the leader's sample a, and first(a) ≤
    first(a') for every later a' (a record is a meeting with none at an earlier b and a leader sample
    ≥ a). So each leader sample needs only its first meeting per follower, and the latest of those
    meetings (b ≥ a here) per robot is its last meeting. Samples go in chunks of `chunk` consecutive
    ones (None: CHUNKS' rule) with bounding circles; chunk pairs whose circles come within the
    distance (a k-d tree over the centres) are the only places samples can meet; each (leader chunk,
    follower) walks its candidate follower chunks in time order, testing only the open leader samples
    near that chunk's circle (each against the chunk's samples), and a leader sample stops at its
    first meeting. The groups are in (follower, leader, leader time) order, so the records are read
    off walking them backwards, with no sort. The distance test is cKDTree's, d² ≤ distance²:
    tests/test_timing_crowd_cost.py checks the result equals the plain computation from close_pairs
    on real plans and random walks."""
    n, g, _ = grid_positions.shape
    empty = np.zeros(0, np.int64)
    last = np.full(n, -1, np.int64)
    if n < 2 or g == 0 or not distance > 0:
        return Records(empty, empty, empty, empty, last)
    if chunk is None:
        dx, dy = np.diff(grid_positions[..., 0], axis=1), np.diff(grid_positions[..., 1], axis=1)
        step = float(np.sqrt((dx * dx + dy * dy).max())) if g > 1 else 0.0
        want = distance / step if step > 0 else DENSE_FROM + 1  # (nobody moves: every sample meets)
        if want > DENSE_FROM:
            chunk = int(min(2 ** int(np.ceil(np.log2(want / 8))), DENSE_CHUNK_MAX))
        else:  # (a power of two: rows of whole integers)
            chunk = int(np.clip(2 ** int(np.ceil(np.log2(max(want, 1.0)))), *CHUNKS))
    nc = -(-g // chunk)
    pts = grid_positions
    if nc * chunk > g:  # pad with the last sample: the circles stay the same, and a follower's first
        # meeting there (index ≥ g, after all real samples) is one it also has at g − 1 and is never read
        pts = np.concatenate([pts, np.repeat(pts[:, -1:], nc * chunk - g, axis=1)], axis=1)
    bx, by = pts[..., 0].reshape(n * nc, chunk), pts[..., 1].reshape(n * nc, chunk)  # (copies)
    # each chunk's circle, a little larger than measured: rounding may not drop a chunk pair that
    # holds a meeting
    centre, rad, _ = bounding_circles(np.stack([bx.T, by.T], axis=-1))
    cx, cy = centre[:, 0].copy(), centre[:, 1].copy()
    robot_of = np.repeat(np.arange(n), nc)
    near = []  # the chunk pairs of two robots whose circles come within the distance
    for c1, c2 in _chunk_pairs(centre, rad, distance):  # (filtered query by query: smaller temporaries)
        keep = robot_of[c1] != robot_of[c2]  # (a robot's own chunks never count)
        c1, c2 = c1[keep], c2[keep]
        dx, dy = cx[c1] - cx[c2], cy[c1] - cy[c2]
        reach = distance + rad[c1] + rad[c2]
        keep = dx * dx + dy * dy <= reach * reach
        near.append((c1[keep], c2[keep]))
    c1, c2 = np.concatenate([c[0] for c in near]), np.concatenate([c[1] for c in near])
    r1, r2 = robot_of[c1], robot_of[c2]
    if len(c1) == 0:
        return Records(empty, empty, empty, empty, last)
    k1, k2 = c1 - r1 * nc, c2 - r2 * nc
    # groups (follower robot, leader robot, leader chunk), each with its follower chunks in time order:
    # the leader chunk no later than the follower's (both ways round when they are the same index)
    swap = k1 > k2
    lead_r, fol_r = np.where(swap, r2, r1), np.where(swap, r1, r2)
    code = ((fol_r * n + lead_r) * nc + np.minimum(k1, k2)) * nc + np.maximum(k1, k2)
    both = np.flatnonzero(k1 == k2)
    code = np.sort(np.r_[code, ((r1[both] * n + r2[both]) * nc + k1[both]) * nc + k1[both]])
    group, fol_k = np.divmod(code, nc)
    starts = np.r_[0, np.flatnonzero(group[1:] != group[:-1]) + 1]
    counts = np.diff(np.r_[starts, len(group)])
    pair, g_lead_k = np.divmod(group[starts], nc)
    g_fol, g_lead = np.divmod(pair, n)
    g_lead_c = g_lead * nc + g_lead_k
    fol_k = fol_k.astype(np.intp)
    first = np.full(len(starts) * chunk, g, np.int64)  # first follower sample after a that meets a
    at_a = np.zeros(first.shape, bool)  # the follower sample at a (same time) meets a
    open_ = (np.arange(chunk) < g - g_lead_k[:, None] * chunk).ravel()  # leader samples without a first
    col = np.tile(np.arange(chunk), len(starts))  # each leader sample's place in its chunk
    samples = np.arange(chunk)
    d2max = distance * distance
    reach2 = (distance + rad) ** 2
    bxf, byf = bx.ravel(), by.ravel()
    lead_base = g_lead_c * chunk  # each group's leader samples in bxf, byf: from here on
    first_hit = _first_true(chunk)
    active = np.arange(len(starts))
    per_pass = max(1, _GROUPS_PER_PASS * 64 // (chunk * chunk))
    for t in range(int(counts.max())):  # the t-th candidate follower chunk of every group at once
        active = active[counts[active] > t]
        active = active[open_.reshape(-1, chunk)[active].any(1)]
        if len(active) == 0:
            break
        for lo in range(0, len(active), per_pass):
            part = active[lo : lo + per_pass]
            fk = fol_k[starts[part] + t]
            fc = g_fol[part] * nc + fk
            # the open leader samples near enough the follower chunk's circle (no other can meet it)
            row, c = np.nonzero(open_.reshape(-1, chunk)[part])
            at = lead_base[part[row]] + c
            lx, ly = bxf[at], byf[at]
            fcr = fc[row]
            ex, ey = lx - cx[fcr], ly - cy[fcr]
            near = np.flatnonzero(ex * ex + ey * ey <= reach2[fcr])
            if len(near) == 0:
                continue
            row, c, lx, ly, fcr = row[near], c[near], lx[near], ly[near], fcr[near]
            fk = fk[row]
            flat = part[row] * chunk + c  # the leader sample's index in first
            d2 = lx[:, None] - bx[fcr]
            d2 *= d2
            dy = ly[:, None] - by[fcr]
            d2 += dy * dy
            hit = d2 <= d2max
            same = np.flatnonzero(fk == g_lead_k[part[row]])  # else every follower sample is later
            if len(same):
                at_a[flat[same]] = hit[same, c[same]]
                hit[same] &= samples > c[same, None]
            found, idx = first_hit(hit)
            done = flat[found]
            first[done] = fk[found] * chunk + idx  # (chunks in time order: the first found)
            open_[done] = False
    lead_a = np.repeat(g_lead_k * chunk, chunk) + col
    # each robot's last meeting: a meeting at (a, b ≥ a) is min(a, b) = a for both robots
    a_met = np.where((first < g) | at_a, lead_a, -1).reshape(-1, chunk).max(1)
    np.maximum.at(last, g_lead, a_met)
    np.maximum.at(last, g_fol, a_met)
    # Per pair, from the latest leader sample back: a record when its first(a) is ≤ all later ones'.
    # The groups are in (pair, leader time) order; walking them backwards, offsetting by the pair
    # (P − pair: grows along the walk) lets one running maximum serve every pair, as in
    # precedence_arrays. Records then come out, forwards, in its order too: within a pair a later
    # record's first(a) is no earlier, so (follower time, leader time) order is leader time order.
    found = first < g
    value = ((n * n - g_fol * n - g_lead) * (g + 1) + g)[:, None] - first.reshape(-1, chunk)
    value = np.where(found.reshape(-1, chunk), value, -1).ravel()[::-1]
    rec = value >= np.r_[-1, np.maximum.accumulate(value)[:-1]]
    rec = np.flatnonzero(rec[::-1] & found)
    grp = rec // chunk
    pair, a, b = g_fol[grp] * n + g_lead[grp], lead_a[rec], first[rec]
    fol, lead = np.divmod(pair, n)
    return Records(fol, b, lead, a, last)


def _first_true(chunk: int):
    """f(hit) for (Q, chunk) booleans: (the rows with a True, the column of their first True). Where a
    row's bytes, padded with False to 1, 2, 4, 8 or 16, fit one or two unsigned integers
    (little-endian), its lowest set byte: 10× faster than argmax over a short axis."""
    width = next((w for w in (1, 2, 4, 8, 16) if w >= chunk), None)
    if width is None or not np.little_endian:

        def plain(hit):
            idx = np.argmax(hit, 1)
            found = np.flatnonzero(hit[np.arange(len(idx)), idx])
            return found, idx[found]

        return plain
    kind = {1: np.uint8, 2: np.uint16, 4: np.uint32}.get(width, np.uint64)

    def lowest_byte(u):
        low = u & (~u + kind(1))  # the lowest set bit: 2^(8 × its byte)
        return (np.frexp(low.astype(np.float64))[1] - 1) >> 3

    def packed(hit):
        if hit.shape[1] != width or not hit.flags.c_contiguous:
            pad = np.zeros((len(hit), width), bool)
            pad[:, : hit.shape[1]] = hit
            hit = pad
        u = hit.view(kind)
        if width <= 8:
            found = np.flatnonzero(u[:, 0])
            return found, lowest_byte(u[found, 0])
        found = np.flatnonzero(u[:, 0] | u[:, 1])
        lo, hi = u[found, 0], u[found, 1]
        in_lo = lo != 0
        return found, np.where(in_lo, lowest_byte(np.where(in_lo, lo, 1)), 8 + lowest_byte(np.where(in_lo, 1, hi)))

    return packed


SMALL_CHUNKS = 0.25  # × the largest chunk radius: chunks up to it are queried among themselves first


def _chunk_pairs(centre: np.ndarray, rad: np.ndarray, distance: float):
    """Every pair of chunks (each pair once, either way round) whose circles may come within the
    distance, a superset of meeting_records' near pairs, as (c1, c2) index arrays, one such pair of
    arrays for each k-d tree query (yielded as made). One k-d tree query at distance + twice the
    largest radius lists pairs of parked robots' chunks (radius ~0) out to that radius too, so
    chunks up to SMALL_CHUNKS × the largest radius are queried among themselves at their own largest
    radius, the rest among themselves and against them (the same near pairs come out: measured on
    e-blocks-100 orca-bias, 7.95 M candidates → 4.71 M, 1.0 → 0.34 s; prioritized-astar 0.11 → 0.04 s)."""
    top = float(rad.max()) if len(rad) else 0.0
    small = rad <= SMALL_CHUNKS * top
    s, big = np.flatnonzero(small), np.flatnonzero(~small)
    if len(s) == 0 or len(big) == 0:
        cand = cKDTree(centre).query_pairs(distance + 2 * top, output_type="ndarray")
        yield cand[:, 0], cand[:, 1]
        return
    rs, rb = float(rad[s].max()), top
    ts, tb = cKDTree(centre[s]), cKDTree(centre[big])
    ss = ts.query_pairs(distance + 2 * rs, output_type="ndarray")
    yield s[ss[:, 0]], s[ss[:, 1]]
    del ss
    bb = tb.query_pairs(distance + 2 * rb, output_type="ndarray")
    yield big[bb[:, 0]], big[bb[:, 1]]
    del bb
    sb = ts.sparse_distance_matrix(tb, distance + rs + rb, output_type="ndarray")
    yield s[sb["i"]], big[sb["j"]]


def precedence(paths: list[RobotPath], grid_positions: np.ndarray, distance: float, pairs=None):
    """Constraints (follower j, threshold S_j, leader i, lead S_i) from the plan (module docstring,
    step 2), as a list of tuples; precedence_arrays gives them as arrays (what time_robots takes)."""
    c = precedence_arrays(paths, grid_positions, distance, pairs)
    return list(zip(c.fol.tolist(), c.thr.tolist(), c.lead.tolist(), c.lead_s.tolist()))


def precedence_arrays(
    paths: list[RobotPath], grid_positions: np.ndarray, distance: float, pairs=None,
    clear_m: float | None = None, follow_steps: int = 0,
):
    """precedence's Constraints as arrays. grid_positions: (N, G, 2) smoothed plan positions on the
    plan-time grid; pairs: their Records (meeting_records, made here if None), their close_pairs
    Meetings (the plain computation, below, that meeting_records is tested against), or close pairs
    oriented already (reorder.Passages: each one's leader first, whatever the plan time). clear_m: each
    record's lead point moved on until the pair is that far apart (cleared_leads, follow_steps its), None:
    as made."""
    n, g, _ = grid_positions.shape
    none = Constraints(np.zeros(0, int), np.zeros(0), np.zeros(0, int), np.zeros(0))
    if n < 2 or distance <= 0:
        return none
    s_grid = np.stack([p.s_grid for p in paths])  # (N, G)
    if pairs is None:
        pairs = meeting_records(grid_positions, distance)

    def made(fol, fol_g, lead, lead_g):
        lead_s = s_grid[lead, lead_g]
        if clear_m is not None:
            lead_s = cleared_leads(fol, fol_g, lead, lead_g, lead_s, s_grid, grid_positions, clear_m, follow_steps)
        return Constraints(fol, s_grid[fol, fol_g], lead, lead_s)

    if isinstance(pairs, Records):
        return made(pairs.fol, pairs.fol_g, pairs.lead, pairs.lead_g)
    if isinstance(pairs, Meetings):
        ri, gi, rj, gj = pairs
        keep = gi != gj
        ri, gi, rj, gj = ri[keep], gi[keep], rj[keep], gj[keep]
        early = gi < gj  # orient: leader = earlier plan time
        lead_r, lead_g = np.where(early, ri, rj), np.where(early, gi, gj)
        fol_r, fol_g = np.where(early, rj, ri), np.where(early, gj, gi)
    else:  # (lead, lead_g, fol, fol_g) oriented already: reorder.Passages
        lead_r, lead_g, fol_r, fol_g = (np.asarray(x, np.int64) for x in pairs)
    if len(lead_r) == 0:
        return none
    if float(n) * n * g * g < 2.0**62:  # one int64 key sorts like the four (pairs are unique): faster
        code = np.sort(((fol_r.astype(np.int64) * n + lead_r) * g + fol_g) * g + lead_g)
        code, lead_g = np.divmod(code, g)
        code, fol_g = np.divmod(code, g)
        fol_r, lead_r = np.divmod(code, n)
    else:
        order = np.lexsort((lead_g, fol_g, lead_r, fol_r))
        fol_r, lead_r, fol_g, lead_g = fol_r[order], lead_r[order], fol_g[order], lead_g[order]
    # Records per (follower, leader) pair, in (follower time, leader time) order: the leader must be
    # further along than for any earlier threshold. Offsetting each pair's leader times by its key
    # (pairs sorted by key) lets one running maximum serve every pair at once.
    key = (fol_r * n + lead_r).astype(np.int64)
    value = key * (g + 1) + lead_g
    before = np.r_[-1, np.maximum.accumulate(value)[:-1]]
    rec = value > before
    return made(fol_r[rec], fol_g[rec], lead_r[rec], lead_g[rec])


# How far past a record's leader sample its lead point may move (grid steps), in fractions of a step
LEAD_STEPS = 2
LEAD_FRACTIONS = 8
LEADS_PER_PASS = 1 << 16  # records moved on per array pass (16 candidate points each)


def cleared_leads(fol, fol_g, lead, lead_g, lead_s, s_grid: np.ndarray, grid_positions: np.ndarray,
                  clear_m: float, follow_steps: int = 0) -> np.ndarray:  # fmt: skip
    """Each record's lead arc length (lead_s, from its leader's grid index lead_g) moved on along its
    leader's samples, by fractions of a grid step and at most LEAD_STEPS steps, until the leader there
    is at least clear_m from the follower's sample fol_g (the last candidate if none is) and, with
    follow_steps > 0, from the follower's path on from there that many grid steps (in the same
    fractions). Why: a record releases the follower once the leader has reached its last conflicting
    sample, where the two may be closer than the plan ever has them by up to one grid step's motion.
    Robots that move close side by side (a ladder) are released there at every step: a closed loop's
    replans (fast plan clocks, 12.5 cm grid steps) failed the proof's clearance by up to 8 cm
    (docs/closed_loop_maps.md, eighteenth session). And a follower released at fol_g runs on towards
    its next threshold while the leader is still at the lead point: a weakened leader crept past by its
    follower failed the proof by 0.04 mm to 2 cm (nineteenth session), hence follow_steps. A static
    leader's point stays (its arc length never grows)."""
    lead_s = np.asarray(lead_s, float).copy()
    if len(lead_s) == 0:
        return lead_s
    g = grid_positions.shape[1]
    w = (np.arange(1, LEAD_FRACTIONS + 1) / LEAD_FRACTIONS)[None, None, :]  # (1, 1, F)

    fol, fol_g, lead, lead_g = (np.asarray(x) for x in (fol, fol_g, lead, lead_g))

    def along(robot, start, steps):  # (k, steps·F) points of each robot's path on from its sample, their s
        lo = np.minimum(start[:, None] + np.arange(steps)[None], g - 1)  # (k, S) each step's first sample
        hi = np.minimum(lo + 1, g - 1)
        p_lo, p_hi = grid_positions[robot[:, None], lo][:, :, None], grid_positions[robot[:, None], hi][:, :, None]
        pts = ((1 - w[..., None]) * p_lo + w[..., None] * p_hi).reshape(len(robot), -1, 2)
        s = ((1 - w) * s_grid[robot[:, None], lo][:, :, None] + w * s_grid[robot[:, None], hi][:, :, None])
        return pts, s.reshape(len(robot), -1)

    for c in range(0, len(lead_s), LEADS_PER_PASS):  # (a crowd's records a pass at a time: small temporaries)
        part = np.arange(c, min(c + LEADS_PER_PASS, len(lead_s)))
        # the follower's threshold sample, and with follow_steps its path on from there: (k, P, 2)
        follower = grid_positions[fol[part], fol_g[part]][:, None]
        if follow_steps:
            follower = np.concatenate([follower, along(fol[part], fol_g[part], follow_steps)[0]], axis=1)
        near = np.linalg.norm(follower - grid_positions[lead[part], lead_g[part]][:, None], axis=-1).min(axis=1)
        kc, follower = part[near < clear_m], follower[near < clear_m]
        if len(kc) == 0:
            continue
        pts, s = along(lead[kc], lead_g[kc], LEAD_STEPS)  # (k, S·F) in order along the path
        gap = np.linalg.norm(pts[:, :, None] - follower[:, None], axis=-1).min(axis=2)
        clear = gap >= clear_m
        first = np.where(clear.any(axis=1), clear.argmax(axis=1), s.shape[1] - 1)
        lead_s[kc] = np.maximum(lead_s[kc], s[np.arange(len(kc)), first])
    return lead_s
