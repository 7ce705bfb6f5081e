"""A tiny real bench: cells run through the full pipeline, tables are recomputed from the saved reports."""

import json

import pytest

from simplan.bench import Variant, aggregate, cell_key, row_from_report, run_bench, write_tables
from simplan.errors import UserError


def test_tiny_bench_end_to_end_and_resume(tmp_path):
    scenarios = ["swap-2", "field-4-s0"]
    variants = [Variant("straight"), Variant("orca-bias")]
    rows = run_bench(scenarios, variants, [0], tmp_path, workers=1, progress=False)
    assert len(rows) == 4
    by_name = {v.name: v for v in variants}
    for r in rows:
        key = cell_key(r["scenario"], by_name[r["planner"]], 0)
        rep = json.loads((tmp_path / "cells" / f"{key}.json").read_text())
        assert row_from_report(rep) == r
        ex = rep["execution"]
        assert r["contacts"] == ex["robot_robot_contacts"] + ex["robot_obstacle_contacts"]
        assert r["length_mean_m"] == pytest.approx(rep["plan"]["length_m"]["mean"])
    swap_straight = next(r for r in rows if r["scenario"] == "swap-2" and r["planner"] == "straight")
    swap_orca = next(r for r in rows if r["scenario"] == "swap-2" and r["planner"] == "orca-bias")
    assert swap_straight["success"] is False and swap_straight["robot_robot_contacts"] >= 1
    assert swap_orca["success"] is True
    # resume: finished cells are kept, nothing is rerun
    stamps = {p.name: p.stat().st_mtime_ns for p in (tmp_path / "cells").iterdir()}
    run_bench(scenarios, variants, [0], tmp_path, workers=1, progress=False)
    assert stamps == {p.name: p.stat().st_mtime_ns for p in (tmp_path / "cells").iterdir()}
    csv_path, md_path = write_tables(rows, tmp_path)
    text = md_path.read_text()
    assert "| swap-2 | straight | 1 | 0 % |" in text and "| swap-2 | orca-bias | 1 | 100 % |" in text
    agg = {(a["scenario"], a["planner"]): a for a in aggregate(rows)}
    assert agg[("swap-2", "straight")]["errors"] == 0
    # another spec into the same folder is refused before any work (its tables would be replaced)
    with pytest.raises(UserError, match="other scenarios or planners"):
        run_bench(["swap-2"], variants, [0], tmp_path, workers=1, progress=False)


def test_bad_variant_options_fail_before_any_work(tmp_path):
    """A variant whose planner refuses its options is bad input (exit 2), not a failed cell."""
    broken = Variant("straight", {"prior": "none"}, "broken")
    with pytest.raises(UserError, match="broken.*takes no option 'prior'"):
        run_bench(["swap-2"], [Variant("straight"), broken], [0], tmp_path, workers=1, progress=False)
    assert not (tmp_path / "cells").exists()


def test_unknown_scenario_fails_before_any_work(tmp_path):
    with pytest.raises(UserError, match="unknown scenario"):
        run_bench(["swop-2"], [Variant("straight")], [0], tmp_path, workers=1, progress=False)
    assert not (tmp_path / "cells").exists() or not any((tmp_path / "cells").iterdir())


def test_variant_parsing():
    v = Variant.parse("us6=diffusion:prior=uniform-sparse:6,steps=50")
    assert (
        v.label == "us6"
        and v.planner == "diffusion"
        and v.options == {"prior": "uniform-sparse:6", "steps": 50}
    )
    assert Variant.parse("orca-bias").name == "orca-bias"
