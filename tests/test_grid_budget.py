"""Planning grids are bounded where they are made: an oversized map is refused in one line, before the
allocation (a 200 × 200 MovingAI map once asked prioritized-astar for 5 GiB of move lists and 19 GiB of
space-time tables)."""

from __future__ import annotations

import pytest

from planners.prioritized_astar.reservation import refuse_oversized
from simplan import cli, limits
from simplan.errors import UserError
from simplan.geometry import ObstacleField, rasterize


def _open_map(tmp_path, side=200):
    (tmp_path / "open.map").write_text(
        f"type octile\nheight {side}\nwidth {side}\nmap\n" + "\n".join("." * side for _ in range(side)) + "\n"
    )
    far = side - 3
    (tmp_path / "open.scen").write_text(
        f"version 1\n0\topen.map\t{side}\t{side}\t2\t2\t{far}\t{far}\t0\n"
        f"0\topen.map\t{side}\t{side}\t{far}\t{far}\t2\t2\t0\n"
    )
    return f"{tmp_path / 'open.map'}@{tmp_path / 'open.scen'}:2"


def test_prioritized_astar_refuses_a_map_too_large_for_its_grid(tmp_path, capsys):
    spec = _open_map(tmp_path)
    out = tmp_path / "run"
    assert cli.main(["run", spec, "--planner", "prioritized-astar", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "M cells" in err[0] and "resolution" in err[0], err
    assert not out.exists()


def test_spacetime_tables_refused_past_their_budget():
    cells = 1000 * 1000
    steps = limits.SPACETIME_BYTES_MAX // (5 * cells) + 1
    with pytest.raises(UserError, match="space-time tables"):
        refuse_oversized(1000, 1000, steps, 0.2)
    refuse_oversized(1000, 1000, steps - 1, 0.2)  # just inside: accepted


def test_continuous_planning_grid_refused_before_allocating():
    side = (limits.PLANNING_GRID_CELLS_MAX**0.5 + 10) * 0.05
    with pytest.raises(UserError, match="M cells"):
        rasterize(ObstacleField([]), (0.0, 0.0), (side, side), 0.05)
    grid = rasterize(ObstacleField([]), (0.0, 0.0), (1.0, 1.0), 0.05)
    assert grid.values.shape == (21, 21)


def test_diffusion_prior_skips_a_planner_that_refuses_the_map(tmp_path):
    """The default prior chain goes on to orca-bias when the map is too large for prioritized-astar."""
    from planners.diffusion.priors import first_feasible_plan
    from simplan.loaders import load_scenario

    scenario = load_scenario(_open_map(tmp_path))
    plan, name = first_feasible_plan(["prioritized-astar", "orca-bias"], scenario, seed=0)
    assert name == "orca-bias"
    assert abs(plan.positions[:, -1] - scenario.goals).max() < 0.1
    with pytest.raises(UserError, match="M cells"):
        first_feasible_plan(["prioritized-astar"], scenario, seed=0)


def test_sdf_in_chunks_equals_one_evaluation():
    """Many points among many obstacles are evaluated in bounded chunks, value for value the same."""
    import numpy as np

    from simplan.geometry import Box, Circle

    rng = np.random.default_rng(0)
    obstacles = [Box(center=tuple(rng.uniform(-50, 50, 2)), size=(1.0, 2.0), yaw=0.3) for _ in range(400)]
    obstacles += [Circle(center=tuple(rng.uniform(-50, 50, 2)), radius=1.0) for _ in range(100)]
    field = ObstacleField(obstacles)
    points = rng.uniform(-60, 60, (1500, 3, 2))  # 4,500 points × 500 obstacles: 3 chunks
    chunked = field.sdf(points)
    assert chunked.shape == (1500, 3)
    assert np.array_equal(chunked, field._sdf(points))
