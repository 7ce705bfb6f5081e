"""The planner contract (simplan.protocol) and the one success rule (simplan.outcome)."""

import pytest

from simplan.errors import UserError
from simplan.outcome import success
from simplan.protocol import LoopHints, check_planner, loop_hints
from simplan.registry import make_planner, planner_names


def test_every_registered_planner_follows_the_contract():
    for name in planner_names():
        if name != "diffusion":  # loads torch weights; its class is checked below without constructing
            assert callable(make_planner(name).plan)
    from planners.diffusion.planner import DiffusionPlanner

    check_planner("diffusion", DiffusionPlanner)
    assert loop_hints(DiffusionPlanner).uses_prior and loop_hints(DiffusionPlanner).timing_speedup == 4.0


class _NoPrior:
    name = "no-prior"

    def plan(self, scenario, seed=0): ...


class _RequiredPrior:
    name = "required-prior"

    def plan(self, scenario, seed=0, prior=...): ...


@pytest.mark.parametrize("cls", [_NoPrior, _RequiredPrior, type("NoPlan", (), {})])
def test_a_planner_off_the_contract_is_a_one_line_error(cls):
    with pytest.raises(UserError, match="plan"):
        check_planner("x", cls)


def test_planners_without_hints_get_the_neutral_ones():
    assert loop_hints(_NoPrior()) == LoopHints(uses_prior=False, timing_speedup=1.0, captured_radius=None)


def _report(reached, contacts=0, stable=True, events=()):
    ex = {
        "robot_robot_contacts": contacts,
        "robot_obstacle_contacts": 0,
        "reached": list(reached),
        "physics": {"stable": stable},
        "events": list(events),
    }
    return {"execution": ex}


def test_success_counts_only_working_robots_and_needs_stable_contact_free_physics():
    stop = {"type": "stop", "time": 1.0, "robot": 1, "applied": True}
    assert success(_report([True, True]))
    assert not success(_report([True, False]))
    assert success(_report([True, False], events=[stop]))  # robot 1 failed: its goal does not count
    assert not success(_report([False, False], events=[stop]))
    assert not success(_report([True, True], contacts=1))
    assert not success(_report([True, True], stable=False))
