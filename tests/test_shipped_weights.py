"""The weights shipped in the package: they load, sample sanely, and plan a swap that physics accepts."""

import numpy as np
import pytest
import torch

from planners.diffusion.planner import DiffusionPlanner
from planners.diffusion.process import DiffusionSchedule, ScheduleConfig, sample_ddim
from planners.diffusion.weights import load_default
from simplan.pipeline import execute_plan
from simplan.plan import plan_metrics
from simplan.scenario import builtin


def test_shipped_weights_load_and_sample_finite_from_the_origin():
    model, meta = load_default()
    assert meta["steps_trained"] > 0 and np.isfinite(meta["final_loss"])
    sched = DiffusionSchedule(ScheduleConfig.from_dict(meta["schedule"]))
    x = sample_ddim(model, sched, (8, 60, 2), 10, torch.Generator().manual_seed(0), clip_x0=3.0)
    assert torch.isfinite(x).all()
    assert torch.equal(x[:, 0], torch.zeros(8, 2))


def test_same_seed_same_plan_bit_for_bit():
    s = builtin("swap-4")
    a = DiffusionPlanner(preset="fast").plan(s, seed=7)
    b = DiffusionPlanner(preset="fast").plan(s, seed=7)
    c = DiffusionPlanner(preset="fast").plan(s, seed=8)
    assert np.array_equal(a.positions, b.positions)
    assert not np.array_equal(a.positions, c.positions)
    assert np.array_equal(a.positions[:, 0], s.starts)


@pytest.mark.parametrize("name", ["swap-4"])
def test_fast_preset_swap_is_contact_free_in_mujoco(name):
    s = builtin(name)
    plan = DiffusionPlanner(preset="fast").plan(s, seed=0)
    m = plan_metrics(plan, s)
    assert m["min_robot_distance_m"] > 2 * s.robot_radius
    ex = execute_plan(s, plan)["execution"]
    assert ex["robot_robot_contacts"] == 0 and ex["robot_obstacle_contacts"] == 0
    assert all(ex["reached"]), ex["goal_error_m"]
