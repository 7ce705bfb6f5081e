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


def test_thread_policy_is_applied_at_startup_not_at_import():
    """Importing the CLI leaves the environment alone; start() limits the pools already loaded (numpy's
    OpenBLAS) to one thread, and a user's own count wins."""
    import json
    import os
    import subprocess
    import sys

    code = (
        "import json, os, numpy, threadpoolctl\n"
        "import simplan.cli\n"
        "before = os.environ.get('OPENBLAS_NUM_THREADS')\n"
        "from simplan.startup import start\n"
        "start()\n"
        "pools = [p['num_threads'] for p in threadpoolctl.threadpool_info()]\n"
        "print(json.dumps([before, os.environ['OPENBLAS_NUM_THREADS'], pools]))\n"
    )
    env = {k: v for k, v in os.environ.items() if not k.endswith("_NUM_THREADS")}
    for user, expect in ((None, 1), ("2", 2)):
        run_env = env if user is None else {**env, "OMP_NUM_THREADS": user}
        out = subprocess.run(
            [sys.executable, "-c", code], env=run_env, capture_output=True, text=True, timeout=60
        )
        before, after, pools = json.loads(out.stdout.strip().splitlines()[-1])
        assert before is None and after == str(expect) and pools and set(pools) == {expect}
