"""Homotopy classes (simplan.homotopy) on hand-made paths, and one strong-prior case of the shipped model."""

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from simplan.homotopy import class_labels, class_shares, entropy_bits, looped, sides, swept_angles

ROOT = Path(__file__).resolve().parents[1]


def arc(radius, a0, a1, n=50, centre=(0.0, 0.0)):
    t = np.linspace(a0, a1, n)
    return np.stack([centre[0] + radius * np.cos(t), centre[1] + radius * np.sin(t)], 1)


def test_swept_angle_is_exact_for_polylines():
    over = arc(2.0, np.pi, 0.0)  # from (-2, 0) over the top to (2, 0): clockwise about the origin
    assert swept_angles(over[None], np.zeros((1, 2)))[0, 0] == pytest.approx(-np.pi, abs=1e-9)
    # a coarse polyline of the same route sweeps the same angle (each segment subtends < π)
    coarse = np.array([[-2.0, 0.0], [-0.1, 5.0], [2.0, 0.0]])
    assert swept_angles(coarse[None], np.zeros((1, 2)))[0, 0] == pytest.approx(-np.pi, abs=1e-9)


def test_sides_of_detours_and_the_line_through_the_centre():
    centres = np.array([[0.0, 0.0], [0.0, 3.0]])
    over = arc(2.0, np.pi, 0.0)  # above the origin, below (0, 3)
    under = arc(2.0, -np.pi, 0.0)  # below both
    line = np.stack([np.linspace(-2, 2, 50), np.zeros(50)], 1)  # through the origin
    got = sides(np.stack([over, under, line]), centres)
    assert got.tolist() == [[-1, 1], [1, 1], [0, 1]]
    assert class_labels(np.stack([over, under, line]), centres) == ["-+", "++", "0+"]


def test_side_does_not_depend_on_where_the_path_ends_or_how_densely_it_is_sampled():
    centre = np.array([[1.0, -0.5]])
    path = np.array([[-3.0, 0.0], [-1.0, 1.0], [1.0, 0.2], [2.0, 0.1], [3.0, 0.0]])
    dense = np.concatenate([np.linspace(a, b, 17, endpoint=False) for a, b in zip(path[:-1], path[1:])] + [path[-1:]])
    assert swept_angles(dense[None], centre)[0, 0] == pytest.approx(swept_angles(path[None], centre)[0, 0], abs=1e-9)
    assert sides(path[None], centre)[0, 0] == -1  # below a path heading +x: on its right, clockwise
    assert sides(path[::-1][None], centre)[0, 0] == 1  # reversed, the same centre is on its left


def test_a_loop_round_an_obstacle_is_flagged():
    loop = np.concatenate([arc(1.0, np.pi, -np.pi), arc(1.0, np.pi, 0.0)[1:]])  # 1.5 turns clockwise
    assert swept_angles(loop[None], np.zeros((1, 2)))[0, 0] == pytest.approx(-3 * np.pi, abs=1e-9)
    assert looped(loop[None], np.zeros((1, 2)))[0, 0]
    assert not looped(arc(1.0, np.pi, 0.0)[None], np.zeros((1, 2)))[0, 0]


def test_shares_and_entropy():
    assert class_shares(["a", "b", "a", "a"]) == {"a": 0.75, "b": 0.25}
    assert entropy_bits(["x"] * 5) == 0.0
    assert entropy_bits(["x", "y"] * 4) == pytest.approx(1.0)


def _controllability():
    spec = importlib.util.spec_from_file_location("controllability", ROOT / "scripts/model/controllability.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_detour_priors_have_the_classes_the_script_names():
    c = _controllability()
    scenario, _ = c.single_agent_task(1)
    centres = np.array([o.center for o in scenario.obstacles])
    for family, label in (("north", "-----"), ("south", "+++++")):
        path = c.detour(c.DETOURS[family], 60)
        assert class_labels(path[None], centres) == [label]
        dense = c.detour(c.DETOURS[family], 2000)
        assert scenario.obstacle_field.sdf(dense).min() > 0.6  # a robot of radius 0.3 fits with room


def test_a_strong_prior_puts_samples_in_its_class():
    """The shipped model, 16 samples of multimodal-1 under the north detour: without a prior few take its
    class; with Uniform-Sparse 30 of it held at w_t ≥ 0.5 at least 90 % do (docs/controllability.md has the
    full sweep; with the paper's w_t, which falls to 0, even a whole-path mask keeps only about a third)."""
    c = _controllability()
    scenario, task = c.single_agent_task(16)
    planner = c.single_agent_planner(None)
    centres = np.array([o.center for o in scenario.obstacles])
    free = class_labels(c.sample(planner, task, None, seed=0), centres)
    prior = c.make_setting_prior("north", "uniform-sparse", 30, task, planner.horizon)
    held = class_labels(c.sample(planner, task, prior, seed=0, floor=0.5), centres)
    assert np.mean([lab == "-----" for lab in held]) >= 0.9
    assert np.mean([lab == "-----" for lab in free]) <= 0.5
    assert len(set(free)) >= 2
