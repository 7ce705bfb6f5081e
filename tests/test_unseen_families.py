"""scripts/maps/make_unseen_families.py's --seed-offset and --robots (docs/maps.md, fifteenth session): the
documented files are unchanged at offset 0, another offset draws another layout, --robots sets the team."""

from __future__ import annotations

import numpy as np
import pytest
import yaml

from scripts.maps import make_map_bench, make_unseen_families


@pytest.fixture()
def two_families(monkeypatch):
    """A catalogue of two quick layouts (a ring and the narrow plus), so main runs in a second."""
    monkeypatch.setattr(
        make_unseen_families,
        "CATALOGUE",
        [("f-ring", 8, lambda n: make_unseen_families.ring(n, 710)),
         ("f-plus-1.4", 4, lambda n: make_unseen_families.plus(n, 1.4, 701))],
    )
    monkeypatch.setattr(make_map_bench, "SEED_OFFSET", 0)  # main sets the module's global


def _load(folder):
    return {p.stem: yaml.safe_load(p.read_text()) for p in sorted(folder.glob("*.yaml"))}


def test_offset_zero_keeps_the_documented_layouts(tmp_path, two_families):
    make_unseen_families.main(["--out", str(tmp_path)])
    files = _load(tmp_path)
    assert sorted(files) == ["f-plus-1.4-4", "f-ring-8"]
    starts, goals, _ = make_unseen_families.ring(8, 710)  # the function at offset 0, as documented
    assert np.allclose([r["start"] for r in files["f-ring-8"]["robots"]], np.round(starts, 3))
    assert np.allclose([r["goal"] for r in files["f-ring-8"]["robots"]], np.round(goals, 3))


def test_another_offset_and_team_size(tmp_path, two_families):
    make_unseen_families.main(["--out", str(tmp_path / "a")])
    make_unseen_families.main(["--out", str(tmp_path / "b"), "--seed-offset", "7300", "--robots", "6"])
    a, b = _load(tmp_path / "a"), _load(tmp_path / "b")
    assert sorted(b) == ["f-plus-1.4-4", "f-ring-6"]  # a plus takes a multiple of 4: 6 → 4
    assert len(b["f-ring-6"]["robots"]) == 6 and len(b["f-plus-1.4-4"]["robots"]) == 4
    assert b["f-plus-1.4-4"]["robots"] != a["f-plus-1.4-4"]["robots"]  # the offset drew another layout


def test_bad_team_size_is_refused(tmp_path, two_families):
    with pytest.raises(SystemExit) as e:
        make_unseen_families.main(["--out", str(tmp_path), "--robots", "1"])
    assert e.value.code == 2
