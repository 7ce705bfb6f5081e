"""Hostile and careless input (issue #11): names are data, outputs stay in their folder, physics that
blows up is reported, one robot works. Every case runs the real CLI in-process with real MuJoCo."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest
import yaml

from simplan.cli import main

# Reproduced on the old code: closes the model attribute, disables contacts, comments out the rest of
# the line up to the template's next comment; a head-on swap then "succeeded" with 0 contacts.
INJECTION = 'x"><option><flag contact="disable"/></option><!--'


def _swap2(tmp_path: Path, name: str, **extra) -> Path:
    spec = {
        "name": name,
        "robots": [{"start": [-3, 0], "goal": [3, 0]}, {"start": [3, 0], "goal": [-3, 0]}],
        **extra,
    }
    path = tmp_path / "scene.yaml"
    path.write_text(yaml.safe_dump(spec))
    return path


def _report(folder: Path) -> dict:
    return json.loads((folder / "report.json").read_text())


def test_name_cannot_switch_contacts_off(tmp_path, capsys):
    """The injection that used to turn a head-on swap into SUCCESS with 0 contacts now reports it."""
    scene = _swap2(tmp_path, INJECTION)
    out = tmp_path / "out"
    assert main(["run", str(scene), "--planner", "straight", "--out", str(out)]) == 1
    rep = _report(out)
    assert rep["scenario"] == INJECTION  # kept as data
    assert rep["execution"]["robot_robot_contacts"] >= 1
    assert rep["execution"]["physics"]["stable"] is True


@pytest.mark.parametrize("name", ['a"b', "<mujoco>", "a&b", '"/><x a="', "x" * 200])
def test_markup_characters_in_names_are_plain_data(tmp_path, name):
    from simplan.scenario import load_scenario
    from simplan.scene import MODEL_NAME, build_mjcf
    from simplan.sim import Simulation

    scenario = load_scenario(_swap2(tmp_path, name))
    assert name not in build_mjcf(scenario)
    sim = Simulation(scenario)
    assert sim.model.names.startswith(MODEL_NAME.encode())


def test_name_is_never_a_path(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    for name in ("../../../escaped", "/tmp/absolute-escape", "x" * 200):
        scene = _swap2(tmp_path, name)
        assert main(["run", str(scene), "--planner", "straight"]) == 1
    runs = tmp_path / "runs"
    made = sorted(p.name for p in runs.iterdir())
    assert len(made) == 3 and all(len(n) <= 80 and "/" not in n for n in made)
    assert not (tmp_path.parent / "escaped").exists()
    assert sorted(os.listdir(tmp_path)) == ["runs", "scene.yaml"]


def test_one_robot_runs_and_reports(tmp_path, capsys):
    out = tmp_path / "mm"
    code = main(["run", "multimodal-1", "--planner", "straight", "--out", str(out)])
    assert code == 1  # straight through the central obstacle: a contact, reported, not a crash
    rep = _report(out)
    assert rep["execution"]["min_robot_distance_m"] is None and rep["execution"]["robot_obstacle_contacts"] >= 1
    assert "Traceback" not in capsys.readouterr().err


def test_unstable_physics_fails_honestly(tmp_path, monkeypatch):
    """A push MuJoCo cannot integrate (NaN/huge velocity, it resets itself): reported as unstable, no
    invented contact, the run fails, and MUJOCO_LOG.TXT is not written into the working directory."""
    monkeypatch.chdir(tmp_path)
    import simplan.limits as limits

    monkeypatch.setattr(limits, "PUSH_MAX", float("inf"))  # past the input bound, to reach physics
    events = [{"type": "push", "time": 1.0, "robot": 0, "dv": [1e10, 0.0]}]
    scene = _swap2(tmp_path, "push", events=events)
    out = tmp_path / "out"
    assert main(["run", str(scene), "--planner", "straight", "--out", str(out)]) == 1
    ex = _report(out)["execution"]
    assert ex["physics"]["stable"] is False and ex["physics"]["warnings"] == {"bad_qvel": 1}
    assert abs(ex["physics"]["unstable_at_s"] - 1.0) < 0.02
    assert ex["contacts"] == []
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists()
