"""The command line as a user types it: exit codes, one-line errors, never a traceback, never overwrite."""

import json
import os
import subprocess
import sys

import numpy as np
import pytest

from tests.test_sim import REQUIRED_KEYS

ENV = {**os.environ, "OMP_NUM_THREADS": "1"}


def simplan(*args, cwd=None):
    return subprocess.run(
        [sys.executable, "-m", "simplan.cli", *map(str, args)],
        capture_output=True,
        text=True,
        cwd=cwd,
        env=ENV,
        timeout=300,
    )


def assert_bad_input(r, fragment):
    assert r.returncode == 2, (r.returncode, r.stdout, r.stderr)
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, r.stderr
    assert "Traceback" not in r.stderr
    assert fragment in lines[0], lines[0]


@pytest.fixture
def plan_file(tmp_path):
    path = tmp_path / "two.npz"
    t = np.linspace(0, 1, 41)[:, None]
    a = np.array([-2.0, 0.0]) + t * np.array([4.0, 0.0])
    b = np.array([2.0, 1.5]) + t * np.array([-4.0, 0.0])  # parallel lanes 1.5 m apart
    np.savez(path, positions=np.stack([a, b]), dt=0.1)
    return path


def test_scenarios_lists_builtins():
    r = simplan("scenarios")
    assert r.returncode == 0
    assert "swap-8" in r.stdout and "obstacle-swap-4" in r.stdout and "multimodal-1" in r.stdout


def test_help_shows_commands():
    r = simplan("--help")
    assert r.returncode == 0
    for cmd in ("run", "plan", "execute", "scenarios"):
        assert cmd in r.stdout


@pytest.mark.parametrize(
    "args, fragment",
    [
        (["run", "swop-4"], "unknown scenario 'swop-4'"),
        (["run", "missing.yaml"], "scenario file not found"),
        (["run", "swap-4", "--planner", "nope"], "unknown planner 'nope' (choices:"),
        (["run", "swap-4", "--planner", "straight", "--prior", "none"], "takes no option 'prior'"),
        (["run", "swap-4", "--planner", "straight", "--no-pin-goal"], "takes no option 'pin_goal'"),
        (["run", "swap-4", "--seed", "x"], "--seed: expected a whole number"),
        (["execute", "swap-4", "missing.npz"], "plan file not found"),
        (["plan", "swap-4", "-o", "nodir/p.npz", "--planner", "straight"], "does not exist"),
        (["plan", "swap-4", "-o", "p.npz", "--planner", "orca-bias:bogus=1"], "takes no option 'bogus'"),
        (["plan", "swap-4", "-o", "p.npz", "--planner", "orca-bias:bias"], "options are key=value, got 'bias'"),
        (["run", "swap-4", "--planner", "diffusion:preset=fast", "--preset", "fast"], "option 'preset' is given by a flag too"),
        (["run", "swap-4", "--planner", "x=orca-bias"], "a label (LABEL=NAME:...) names bench variants only"),
        (["frobnicate"], "invalid choice"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(tmp_path, args, fragment):
    assert_bad_input(simplan(*args, cwd=tmp_path), fragment)


def test_usage_errors_name_the_command_once(tmp_path):
    top = simplan("frobnicate", cwd=tmp_path)
    assert_bad_input(top, "invalid choice")
    assert top.stderr.startswith("simplan: error: argument COMMAND"), top.stderr
    sub = simplan("run", "swap-4", "--seed", cwd=tmp_path)
    assert_bad_input(sub, "expected one argument")
    assert sub.stderr.startswith("simplan: error: simplan run: argument --seed"), sub.stderr


def test_bad_yaml_and_wrong_robot_count(tmp_path, plan_file):
    bad = tmp_path / "bad.yaml"
    bad.write_text("robots:\n  - {start: [0, 0], goal: [1, oops]}\n")
    assert_bad_input(simplan("run", bad, cwd=tmp_path), "robots[0].goal[1]: expected a number")
    assert_bad_input(simplan("execute", "swap-4", plan_file, cwd=tmp_path), "2 robots, the scenario has 4")


def test_plan_refuses_to_overwrite(tmp_path):
    out = tmp_path / "p.npz"
    out.write_bytes(b"precious")
    assert_bad_input(simplan("plan", "swap-4", "--planner", "straight", "-o", out), "refusing to overwrite")
    assert out.read_bytes() == b"precious"


def test_planner_options_in_the_planner_spec(tmp_path):
    """run and plan take bench's NAME:key=value spec (the README's diffusion:keep_clearance=1): the
    options reach the planner (orca-bias's bias changes its plan)."""
    plans = {}
    for spec in ("orca-bias", "orca-bias:bias=0.9"):
        out = tmp_path / f"{spec.replace(':', '_').replace('=', '_')}.npz"
        r = simplan("plan", "swap-4", "--planner", spec, "-o", out)
        assert r.returncode == 0, r.stderr
        with np.load(out) as f:
            plans[spec] = f["positions"]
    a, b = plans.values()
    assert a.shape != b.shape or not np.array_equal(a, b)


def test_plan_writes_a_loadable_file(tmp_path):
    out = tmp_path / "p.npz"
    r = simplan("plan", "swap-4", "--planner", "straight", "-o", out)
    assert r.returncode == 0, r.stderr
    with np.load(out) as f:
        assert f["positions"].shape[0] == 4 and float(f["dt"]) == pytest.approx(0.1)


def test_pin_goal_flag_reaches_the_diffusion_planner(tmp_path):
    from simplan.plan import load_plan

    pinned = {}
    for flag in ("--pin-goal", "--no-pin-goal"):
        out = tmp_path / f"{flag}.npz"
        r = simplan("plan", "swap-2", "--preset", "fast", flag, "-o", out)
        assert r.returncode == 0, r.stderr
        pinned[flag] = load_plan(out).info["pin_goal"]
    assert pinned == {"--pin-goal": True, "--no-pin-goal": False}


def test_run_refuses_an_out_dir_with_results(tmp_path):
    out = tmp_path / "res"
    out.mkdir()
    (out / "report.json").write_text("{}")
    assert_bad_input(simplan("run", "swap-2", "--planner", "straight", "--out", out), "already holds files")
    assert (out / "report.json").read_text() == "{}"


def test_run_straight_swap_collides_exit_1_and_report_has_every_key(tmp_path):
    r = simplan("run", "swap-2", "--planner", "straight", "--out", tmp_path / "o", cwd=tmp_path)
    assert r.returncode == 1, r.stderr
    assert "FAILED" in r.stdout
    rep = json.loads((tmp_path / "o" / "report.json").read_text())
    for key in ("scenario", "planner", "seed", "robots", "success", "plan", "timing", "execution", "video"):
        assert key in rep
    for key in ("seconds", "length_m", "min_robot_distance_m", "min_obstacle_clearance_m", "goal_error_m"):
        assert key in rep["plan"]
    assert {"duration_s", "stretch"} <= set(rep["timing"])
    ex = rep["execution"]
    assert REQUIRED_KEYS <= set(ex)
    assert rep["success"] is False and ex["robot_robot_contacts"] >= 1
    # the default output folder never reuses one with results
    r1 = simplan("run", "swap-2", "--planner", "straight", cwd=tmp_path)
    r2 = simplan("run", "swap-2", "--planner", "straight", cwd=tmp_path)
    assert r1.returncode == r2.returncode == 1
    assert sorted(p.name for p in (tmp_path / "runs").iterdir()) == [
        "swap-2-straight-seed0",
        "swap-2-straight-seed0-2",
    ]


def test_execute_validates_a_user_plan(tmp_path, plan_file):
    scen = tmp_path / "two.yaml"
    scen.write_text(
        "name: two\nrobots:\n  - {start: [-2.0, 0.0], goal: [2.0, 0.0]}\n  - {start: [2.0, 1.5], goal: [-2.0, 1.5]}\n"
    )
    r = simplan("execute", scen, plan_file, "--out", tmp_path / "ex")
    assert r.returncode == 0, r.stdout + r.stderr
    rep = json.loads((tmp_path / "ex" / "report.json").read_text())
    assert rep["success"] is True and rep["execution"]["robot_robot_contacts"] == 0


@pytest.mark.parametrize(
    "positions, dt, fragment",
    [
        (np.zeros((4, 1, 2)), 0.1, "T≥2"),  # fewer than 2 waypoints
        (np.full((4, 5, 2), np.nan), 0.1, "NaN"),
        (np.zeros((4, 5, 2)), 0.0, "dt"),
    ],
)
def test_execute_refuses_bad_plans_in_one_line(tmp_path, positions, dt, fragment):
    path = tmp_path / "bad.npz"
    np.savez(path, positions=positions, dt=dt)
    assert_bad_input(simplan("execute", "swap-4", path, cwd=tmp_path), fragment)


def test_out_of_memory_is_one_line_not_a_traceback(monkeypatch, capsys):
    """Within every input bound a run may still need more memory than the machine has (docs/qa.md,
    fifteenth session: the timing of a plan at the size bound under `ulimit -v 4000000` was a MemoryError
    traceback): one line, exit 1 (not bad input)."""
    from simplan import cli

    def exhausted(args):
        raise MemoryError

    monkeypatch.setattr(cli, "cmd_scenarios", exhausted)
    assert cli.main(["scenarios"]) == 1
    err = capsys.readouterr().err
    assert err.startswith("simplan: error: out of memory") and err.count("\n") == 1 and "Traceback" not in err
