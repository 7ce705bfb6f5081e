"""Which plan the diffusion planner hands on when its candidates fail the exact check (planner._choose)."""

import numpy as np

from planners.diffusion.choose import choose as _choose
from planners.diffusion.planner import default_candidates
from simplan.geometry import Box
from simplan.plan import Plan
from simplan.prior import Prior
from simplan.scenario import Scenario

# two robots swapping along x: straight lines collide at the origin, a 2 m side-step does not
S = Scenario("t", np.array([[-3.0, 0.0], [3.0, 0.0]]), np.array([[3.0, 0.0], [-3.0, 0.0]]), 0.3, ())
T = 41
LINE = np.linspace(0, 1, T)[None, :, None] * (S.goals - S.starts)[:, None] + S.starts[:, None]
BULGE = np.sin(np.linspace(0, np.pi, T))[None, :] * np.array([[1.0], [-1.0]])
APART = LINE + np.stack([np.zeros_like(BULGE), BULGE], -1)  # (2, T, 2): the robots pass 2 m apart
COLLIDING = np.stack([LINE, LINE])  # (B = 2, N, T, 2)


def prior_with(positions):
    plan = Plan(positions=positions, dt=0.1, info={})
    return Prior(trajectory=positions, mask=np.ones((2, T), bool), spec="test", seconds=4.0, plan=plan)


def test_a_feasible_refined_candidate_wins_over_everything():
    teams = np.stack([LINE, APART])
    c = _choose(teams, COLLIDING, prior_with(APART), S, 0.1)
    assert c.label == "refined 1" and np.array_equal(c.positions, APART) and "raw" not in c.checks
    assert c.feasible and c.checks["refined"][1]["feasible"]


def test_a_feasible_raw_sample_is_returned_when_no_refined_one_passes():
    c = _choose(COLLIDING, np.stack([LINE, APART]), None, S, 0.1)
    assert c.label == "raw 1" and np.array_equal(c.positions, APART) and c.feasible
    assert [k["feasible"] for k in c.checks["raw"]] == [False, True]


def test_the_prior_plan_is_returned_only_when_every_sample_fails_and_it_passes():
    c = _choose(COLLIDING, COLLIDING, prior_with(APART), S, 0.2)
    assert c.label == "prior" and np.array_equal(c.positions, APART) and c.dt == 0.1 and c.feasible
    # a repair that cannot help is tried first and reported
    c = _choose(COLLIDING, COLLIDING, prior_with(APART), S, 0.2, repair=lambda team: team)
    assert c.label == "prior" and not c.checks["repaired"][0]["feasible"] and c.feasible
    # a prior that fails too: the least-bad candidate, labelled as what it is, never a feasible-looking one
    c = _choose(COLLIDING, COLLIDING, prior_with(LINE), S, 0.1)
    assert c.label.startswith("refined") and not c.checks["prior"][0]["feasible"] and not c.feasible


def test_a_repair_that_passes_is_taken():
    c = _choose(COLLIDING, COLLIDING, None, S, 0.1, repair=lambda team: APART)
    assert c.label == "repaired 0" and np.array_equal(c.positions, APART) and c.feasible


def test_default_candidates_keep_the_batch_bounded():
    box = (Box((50.0, 50.0), (1.0, 1.0), 0.0),)

    def sc(n, obstacles):
        return Scenario("t", np.zeros((n, 2)) + np.arange(n)[:, None], np.zeros((n, 2)), 0.3, obstacles)
    assert default_candidates(sc(10, ())) == 1
    assert [default_candidates(sc(n, box)) for n in (4, 32, 36, 100)] == [2, 2, 1, 1]
