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
