"""Hostile and careless input (issue #11): names are data, outputs stay in their folder, physics that
blows up is reported, one robot works. Every case runs the real CLI in-process with real MuJoCo."""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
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
    from simplan.loaders import load_scenario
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


# ---------------------------------------------------------------- files and outputs


def _one_line_exit_2(argv, capsys) -> str:
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("simplan: error: "), err
    return err[0]


def test_yaml_aliases_and_duplicate_keys_are_refused(tmp_path, capsys):
    bomb = tmp_path / "bomb.yaml"
    lines = ["a0: &a0 [x, x, x, x, x, x, x, x, x]"]
    lines += [f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 9)}]" for i in range(1, 9)]
    bomb.write_text("\n".join(lines + ["robots: *a8"]) + "\n")  # 9^9 strings if expanded
    assert "aliases" in _one_line_exit_2(["plan", str(bomb), "-o", str(tmp_path / "p.npz")], capsys)
    dup = tmp_path / "dup.yaml"
    dup.write_text("robot_radius: 0.3\nrobot_radius: 0.2\nrobots: []\n")
    assert "duplicate key 'robot_radius'" in _one_line_exit_2(["plan", str(dup), "-o", "x.npz"], capsys)


def test_exponent_without_a_dot_is_a_number(tmp_path):
    from simplan.loaders import load_scenario

    path = _swap2(tmp_path, "e")
    path.write_text(path.read_text() + "robot_radius: 3e-1\n")
    assert load_scenario(path).robot_radius == 0.3


@pytest.mark.parametrize(
    "arrays, message",
    [
        ({"positions": np.zeros((2, 5, 2)), "dt": 1e6}, "dt must be in"),
        ({"positions": np.zeros((2, 5, 2)), "dt": np.complex128(0.1 + 1j)}, "single real number"),
        ({"positions": np.zeros((2, 5, 2), complex), "dt": 0.1}, "real numbers"),
        ({"positions": np.full((2, 5, 2), 1e300), "dt": 0.1}, "from the origin"),
        ({"positions": np.array([[[0, 0], [400, 0]], [[1, 1], [2, 2]]], float), "dt": 0.1}, "jumps"),
        ({"positions": np.zeros((2, 5, 2)), "dt": 0.1, "info": np.array("[1, 2]")}, "mapping"),
        ({"positions": np.zeros((2, 200_001, 2), np.int8), "dt": 0.1}, "waypoints"),
    ],
)
def test_plan_files_are_checked_before_any_simulation(tmp_path, arrays, message):
    from simplan.errors import UserError
    from simplan.plan import load_plan

    np.savez(tmp_path / "p.npz", **arrays)
    with pytest.raises(UserError, match=message):
        load_plan(tmp_path / "p.npz")


@pytest.mark.parametrize(
    "change, message",
    [
        ({"horizon": 64}, "differs from model.horizon"),
        ({"dt": 0}, "dt: must be in"),
        ({"scale_m": 0}, "scale_m: must be in"),
        ({"schedule": {"K": 10**12}}, "schedule.K"),
        ({"model": {"dim": 80000}}, "model.dim"),
        ({"model": {"dim_mults": [1, 2, 4, 64]}}, "dim_mults"),
    ],
)
def test_weights_records_are_checked_before_the_network_is_built(tmp_path, change, message):
    from planners.diffusion.weights import DEFAULT_DIR, load_weights
    from simplan.errors import UserError

    meta = json.loads((DEFAULT_DIR / "default.json").read_text())
    for key, value in change.items():
        meta[key] = {**meta[key], **value} if isinstance(value, dict) else value
    (tmp_path / "w.json").write_text(json.dumps(meta))
    os.symlink(DEFAULT_DIR / "default.safetensors", tmp_path / "w.safetensors")
    with pytest.raises(UserError, match=message):
        load_weights(tmp_path / "w")


@pytest.mark.parametrize(
    "argv",
    [
        ["run", "swap-2", "--planner", "straight", "--out", "/proc/simplan-test"],
        ["plan", "swap-2", "--planner", "straight", "-o", "/proc/simplan-test.npz"],
        ["run", "swap-2", "--planner", "straight", "--video", "/proc/simplan-test.mp4"],
        ["dataset", "--n", "10", "--out", "/proc/simplan-test.npz"],
    ],
)
def test_unwritable_outputs_are_refused_before_any_work(argv, capsys, monkeypatch, tmp_path):
    monkeypatch.chdir(tmp_path)
    calls = []
    import simplan.pipeline as pipeline

    monkeypatch.setattr(pipeline, "make_plan", lambda *a, **k: calls.append(a) or pytest.fail("planned"))
    assert "cannot write in /proc" in _one_line_exit_2(argv, capsys)
    assert not calls and list(tmp_path.iterdir()) == []


def test_a_folder_that_gains_files_during_a_run_is_not_overwritten(tmp_path, monkeypatch, capsys):
    """Another writer puts a file into --out while we simulate: it survives, our results land in a
    fresh sibling (said on stderr), nothing is lost."""
    import simplan.pipeline as pipeline

    out = tmp_path / "out"
    real = pipeline.time_and_execute

    def intruding(*args, **kwargs):
        result = real(*args, **kwargs)
        out.mkdir()
        (out / "theirs.txt").write_text("their data\n")
        return result

    monkeypatch.setattr(pipeline, "time_and_execute", intruding)
    assert main(["run", "swap-2", "--planner", "straight", "--out", str(out)]) == 1
    assert sorted(p.name for p in out.iterdir()) == ["theirs.txt"]
    assert (out / "theirs.txt").read_text() == "their data\n"
    sibling = tmp_path / "out-2"
    assert {"plan.npz", "report.json"} <= {p.name for p in sibling.iterdir()}
    assert "changed during the run" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out", "out-2"]  # no temporary left behind


def test_plan_output_that_appears_during_planning_is_kept(tmp_path, monkeypatch, capsys):
    import simplan.pipeline as pipeline

    target = tmp_path / "p.npz"
    real = pipeline.make_plan

    def intruding(*args, **kwargs):
        target.write_text("theirs")
        return real(*args, **kwargs)

    monkeypatch.setattr(pipeline, "make_plan", intruding)
    assert main(["plan", "swap-2", "--planner", "straight", "-o", str(target)]) == 0
    assert target.read_text() == "theirs" and (tmp_path / "p-2.npz").is_file()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["p-2.npz", "p.npz"]


def test_messages_are_one_bounded_line(tmp_path, capsys):
    """Control characters and huge values from argv or files never make a message long or multi-line."""
    line = _one_line_exit_2(["scenarios", "a\nb\x1b[31m"], capsys)
    assert "\\n" in line or "\\x1b" in line
    path = tmp_path / "s.yaml"
    path.write_text("robots:\n  - {start: [" + "9" * 400 + ", 0], goal: [3, 0]}\n")
    assert len(_one_line_exit_2(["plan", str(path), "-o", "x.npz"], capsys)) < 300


def test_bare_simplan_prints_usage_and_exits_2(capsys):
    assert "usage: simplan COMMAND" in _one_line_exit_2([], capsys)
