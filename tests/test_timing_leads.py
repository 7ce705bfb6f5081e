"""A precedence record's lead point moved on until the pair is clear (meetings.cleared_leads), against a plain
loop, and on a real closed-loop replan whose per-robot timing failed the proof's clearance without it."""

import numpy as np

from simplan.scenario import Limits
from simplan.timing import meetings, time_plan
from simplan.timing.meetings import cleared_leads
from tests.replans import load_replan


def _plain(fol, fol_g, lead, lead_g, lead_s, s_grid, grid_positions, clear_m, follow_steps=0):
    """cleared_leads, one record and one candidate point at a time."""
    out = lead_s.copy()
    g = grid_positions.shape[1]

    def gap(p, k):  # from the follower's threshold sample and its path follow_steps on
        j, b = fol[k], fol_g[k]
        d = np.linalg.norm(p - grid_positions[j, b])
        for st in range(follow_steps):
            lo, hi = min(b + st, g - 1), min(b + st + 1, g - 1)
            for q in range(1, meetings.LEAD_FRACTIONS + 1):
                w = q / meetings.LEAD_FRACTIONS
                d = min(d, np.linalg.norm(p - (1 - w) * grid_positions[j, lo] - w * grid_positions[j, hi]))
        return d

    for k in range(len(fol)):
        i, a = lead[k], lead_g[k]
        if gap(grid_positions[i, a], k) >= clear_m:
            continue
        chosen = None
        for st in range(meetings.LEAD_STEPS):
            lo, hi = min(a + st, g - 1), min(a + st + 1, g - 1)
            for q in range(1, meetings.LEAD_FRACTIONS + 1):
                w = q / meetings.LEAD_FRACTIONS
                s = (1 - w) * s_grid[i, lo] + w * s_grid[i, hi]
                chosen = s
                if gap((1 - w) * grid_positions[i, lo] + w * grid_positions[i, hi], k) >= clear_m:
                    break
            else:
                continue
            break
        out[k] = max(out[k], chosen)
    return out


def test_cleared_leads_equal_a_plain_loop_on_random_walks(monkeypatch):
    monkeypatch.setattr(meetings, "LEADS_PER_PASS", 3)  # (several passes: the same as one)
    rng = np.random.default_rng(7)
    for _ in range(40):
        n, g = int(rng.integers(2, 5)), int(rng.integers(3, 30))
        grid_positions = np.cumsum(rng.normal(0, 0.1, (n, g, 2)), axis=1)
        steps = np.linalg.norm(np.diff(grid_positions, axis=1), axis=-1)
        s_grid = np.concatenate([np.zeros((n, 1)), np.cumsum(steps, axis=1)], axis=1)
        m = int(rng.integers(1, 20))
        fol, lead = rng.integers(0, n, m), rng.integers(0, n, m)
        lead = np.where(lead == fol, (lead + 1) % n, lead)
        fol_g, lead_g = rng.integers(0, g, m), rng.integers(0, g, m)
        lead_s = s_grid[lead, lead_g]
        clear_m = float(rng.uniform(0.05, 0.5))
        for follow in (0, 1, 2):
            got = cleared_leads(fol, fol_g, lead, lead_g, lead_s, s_grid, grid_positions, clear_m, follow)
            want = _plain(fol, fol_g, lead, lead_g, lead_s, s_grid, grid_positions, clear_m, follow)
            np.testing.assert_allclose(got, want, rtol=0, atol=1e-12)
            assert np.all(got >= lead_s)


def test_a_replans_ladders_released_at_grid_samples_keep_the_planned_clearance(monkeypatch):
    # A replan of b-twodoors-1.4-8 (closed loop, robot 0 at 0.3 m/s, seed 0, t = 10.5 s): robots pass the
    # doors side by side, and the per-robot timing released them at grid samples 12.5 cm of motion
    # apart, 3 cm closer than the plan's minimum − 5 cm (robots 0 and 7): the proof failed and the team
    # clock ran all eight at 0.3 m/s (39.3 s). With the records' lead points clear, it is proven.
    import simplan.timing as timing

    plan, options = load_replan("slowed_twodoors_ladders")
    ref = time_plan(plan, Limits(), **options)
    assert ref.method == "robots" and ref.info["proof"]["ok"]
    finish = ref.finish_times()
    team = time_plan(plan, Limits(), **{**options, "timing": "team"}).finish_times()
    assert finish[[4, 6, 7]].max() < 0.7 * team.max()
    monkeypatch.setattr(timing, "RECORD_MARGIN_M", -1.0)  # (premise: the records as made, none moved)
    plain = time_plan(plan, Limits(), **options)
    assert plain.method == "team" and "failed its proof" in plain.info["fallback"]


def test_a_weakened_leader_crept_past_is_cleared_of_its_followers_path_where_the_proof_failed(monkeypatch):
    # A replan of b-door-1.2-4 (closed loop, robot 0 at 0.3 m/s, seed 0, t = 2.5 s): robot 3 creeps behind
    # robot 0 towards the door, released record by record; between its thresholds it came 0.04 mm closer
    # than the plan's minimum − 5 cm, the proof failed and the team clock ran all four at 0.3 m/s. Searched
    # again with each lead point also clear of the follower's path a grid step on, it is proven.
    import simplan.timing as timing

    plan, options = load_replan("slowed_door_creep")
    ref = time_plan(plan, Limits(), **options)
    assert ref.method == "robots" and ref.info["proof"]["ok"], ref.info["fallback"]
    team = time_plan(plan, Limits(), **{**options, "timing": "team"}).finish_times()
    assert ref.finish_times()[1:].max() < 0.7 * team.max()
    monkeypatch.setattr(timing, "FOLLOW_STEPS", 0)  # (premise: the lead points cleared of the threshold alone)
    plain = time_plan(plan, Limits(), **options)
    assert plain.method != "robots" and "failed its proof" in plain.info["fallback"]
