"""Property-based fuzzing of the input contract (issue #11), through `simplan.cli.main(argv)` in-process.

Generated scenario YAML, plan files and command lines; for every one: the exit status is 0, 1 or 2,
an exit 2 says one line on stderr, nothing raises out of main (a traceback), and no file appears
outside the example's output folder. Examples are kept cheap (most are refused before any work; the
few valid ones use the `straight` planner on tiny scenes). Derandomized, so CI runs the same ~1,100
inputs every time (the budget is in docs/input-contract.md).
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import tempfile
from pathlib import Path

import numpy as np
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from simplan.cli import main

FUZZ = settings(
    derandomize=True,
    deadline=None,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.large_base_example],
)

# ---------------------------------------------------------------- values, hostile and plausible

NUMBERS = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(min_value=-(10**400), max_value=10**400),
    st.sampled_from([0, -1, 1e-9, 1e308, 2**64, -0.0, 1e6, 500.0001]),
)
JUNK = st.one_of(
    st.none(),
    st.booleans(),
    st.text(max_size=12),
    NUMBERS,
    st.lists(st.integers(-3, 3), max_size=3),
    st.dictionaries(st.text(max_size=4), st.integers(), max_size=2),
)
SMALL = st.floats(-6, 6, allow_nan=False)
POINT = st.one_of(st.tuples(SMALL, SMALL).map(list), st.lists(NUMBERS, max_size=3), JUNK)
ROBOT = st.one_of(
    st.fixed_dictionaries({"start": POINT, "goal": POINT}),
    st.dictionaries(st.sampled_from(["start", "goal", "speed"]), POINT, max_size=3),
    JUNK,
)
OBSTACLE = st.one_of(
    st.fixed_dictionaries({"type": st.just("circle"), "center": POINT, "radius": st.one_of(st.floats(0.1, 1.0), NUMBERS)}),
    st.fixed_dictionaries(
        {"type": st.just("box"), "center": POINT, "size": POINT}, optional={"yaw": st.one_of(SMALL, NUMBERS)}
    ),
    JUNK,
)
EVENT = st.one_of(
    st.fixed_dictionaries(
        {"type": st.sampled_from(["push", "stop", "speed_limit", "obstacle", "teleport"])},
        optional={
            "time": st.one_of(st.floats(0, 5), NUMBERS),
            "robot": st.one_of(st.integers(-1, 4), JUNK),
            "dv": POINT,
            "v_max": st.one_of(st.floats(0.1, 2), NUMBERS),
            "obstacle": OBSTACLE,
        },
    ),
    JUNK,
)
LIMITS = st.one_of(
    st.fixed_dictionaries(
        {},
        optional={
            "v_max": st.one_of(st.floats(0.5, 2.0), NUMBERS),
            "a_max": st.one_of(st.floats(0.5, 4.0), NUMBERS),
            "warp": JUNK,
        },
    ),
    JUNK,
)
NAMES = st.one_of(
    st.text(max_size=40),
    st.text(alphabet='<>&"\'/\\.:%$\0\n', max_size=30),
    st.sampled_from(['x"><option><flag contact="disable"/></option><!--', "../../../escaped", "/tmp/abs", "n" * 300]),
    JUNK,
)
SCENARIO = st.fixed_dictionaries(
    {},
    optional={
        "name": NAMES,
        "robot_radius": st.one_of(st.floats(0.05, 0.4), NUMBERS, JUNK),
        "robots": st.one_of(st.lists(ROBOT, min_size=1, max_size=4), JUNK),
        "obstacles": st.one_of(st.lists(OBSTACLE, max_size=3), JUNK),
        "limits": LIMITS,
        "events": st.one_of(st.lists(EVENT, max_size=3), JUNK),
        "grid": JUNK,
        "colour": JUNK,
    },
)
ALIAS_BOMB = "a: &a [x, x, x]\nb: &b [*a, *a, *a]\nc: &c [*b, *b, *b]\nrobots: *c\n"
RAW_YAML = st.one_of(
    st.just(ALIAS_BOMB),
    st.just("robots: []\nrobots: []\n"),
    st.just("!!python/object/apply:os.system ['echo pwned']\n"),
    st.text(max_size=120),
    st.builds(lambda n: "[" * n + "]" * n, st.integers(1, 5000)),
)


def _dump(d: dict) -> str:
    try:
        return yaml.safe_dump(d, allow_unicode=True)
    except yaml.YAMLError:
        return "{}"


YAML_TEXT = st.one_of(SCENARIO.map(_dump), SCENARIO.map(_dump), SCENARIO.map(_dump), RAW_YAML)

# ---------------------------------------------------------------- running one example


@contextlib.contextmanager
def _sandbox():
    """A fresh working directory for one example; yields it, restores the old one."""
    old = os.getcwd()
    with tempfile.TemporaryDirectory(prefix="simplan-fuzz-") as d:
        os.chdir(d)
        try:
            yield Path(d)
        finally:
            os.chdir(old)


def _check_main(argv: list[str], cwd: Path, allowed_new: set[str], expected=(0, 1, 2)) -> int:
    """Run main(argv) and assert the contract; returns the exit status."""
    before = set(os.listdir(cwd))
    err, out = io.StringIO(), io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
        code = main(argv)  # an exception here is a traceback: the test fails with it
    assert code in expected, (argv, code, err.getvalue()[-300:])
    lines = [ln.split("\r")[-1] for ln in err.getvalue().splitlines()]
    lines = [ln for ln in lines if ln.strip()]
    if code == 2:
        assert len(lines) == 1 and lines[0].startswith("simplan: error: "), (argv, lines[:3])
        assert len(lines[0]) < 600, lines[0][:200]
    new = set(os.listdir(cwd)) - before
    assert new <= allowed_new, (argv, sorted(new - allowed_new))
    return code


# ---------------------------------------------------------------- scenario files


@settings(FUZZ, max_examples=400)
@given(YAML_TEXT)
def test_scenario_yaml_fuzz(text):
    with _sandbox() as cwd:
        Path("s.yaml").write_text(text)
        os.mkdir("out")
        code = _check_main(["plan", "s.yaml", "-o", "out/p.npz", "--planner", "straight"], cwd, set(), (0, 2))
        assert (code == 0) == Path("out/p.npz").is_file()
        assert [p.name for p in Path("out").iterdir()] in ([], ["p.npz"])  # no temporary left behind


@settings(FUZZ, max_examples=40)
@given(st.binary(max_size=300))
def test_scenario_bytes_fuzz(data):
    with _sandbox() as cwd:
        Path("s.yaml").write_bytes(data)
        os.mkdir("out")
        _check_main(["plan", "s.yaml", "-o", "out/p.npz", "--planner", "straight"], cwd, set(), (0, 2))


VALID_SMALL = st.builds(
    lambda dx, dy, r, name: {
        "name": name,
        "robot_radius": r,
        "robots": [{"start": [-2.0, dy], "goal": [2.0 + dx, -dy]}, {"start": [2.0, -dy - 1.0], "goal": [-2.0, dy + 1.0]}],
    },
    st.floats(-0.5, 0.5),
    st.floats(-0.5, 0.5),
    st.floats(0.1, 0.3),
    NAMES.filter(lambda n: isinstance(n, str)),
)


@settings(FUZZ, max_examples=8)
@given(VALID_SMALL)
def test_small_real_runs(spec):
    """A few full runs (plan, time, MuJoCo) with hostile names: exit 0/1, results only in runs/."""
    with _sandbox() as cwd:
        Path("s.yaml").write_text(yaml.safe_dump(spec, allow_unicode=True))
        code = _check_main(["run", "s.yaml", "--planner", "straight"], cwd, {"runs"})
        if code != 2:
            (folder,) = list(Path("runs").iterdir())
            assert len(folder.name) <= 80 and not folder.name.startswith(".")
            report = json.loads((folder / "report.json").read_text())
            assert report["scenario"] == spec["name"] and report["execution"]["physics"]["stable"]
            assert code == (0 if report["success"] else 1)


# ---------------------------------------------------------------- plan files

DTYPES = st.sampled_from([np.float64, np.float32, np.int64, np.int8, np.complex128, np.bool_, np.dtype("<U3")])
ANY_ARRAY = hnp.arrays(DTYPES, hnp.array_shapes(min_dims=0, max_dims=4, max_side=5))


def _swap2_plan(noise: np.ndarray, t: int) -> np.ndarray:
    base = np.stack([np.linspace([-3.0, 0.0], [3.0, 0.0], t), np.linspace([3.0, 0.0], [-3.0, 0.0], t)])
    return base + noise[: 2 * t * 2].reshape(2, t, 2) if noise.size >= 4 * t else base


VALIDISH_POSITIONS = st.builds(
    _swap2_plan, hnp.arrays(np.float64, 32, elements=st.floats(-0.3, 0.3)), st.integers(2, 8)
)
HOSTILE_POSITIONS = st.one_of(
    ANY_ARRAY,
    st.builds(lambda s: np.full((2, 5, 2), s), st.sampled_from([1e300, -1e6, 1e3, np.nan, np.inf])),
    st.builds(lambda k: np.zeros((k, 5, 2)), st.integers(1, 4)),
)
DT = st.one_of(
    st.floats(0.05, 1.0),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([1e6, 0.0, -0.1, 1e-9, 0.1 + 1j]),
    hnp.arrays(np.float64, st.integers(0, 3)),
    st.just("0.1"),
)
INFO = st.one_of(
    st.none(),
    st.dictionaries(st.sampled_from(["planner", "seed", "note"]), JUNK, max_size=3).map(json.dumps),
    st.sampled_from(["[1, 2]", '"text"', "{bad json", "1e999", '{"seed": -1}', '{"planner": ""}']),
    st.text(max_size=30),
)


@st.composite
def plan_files(draw) -> dict:
    positions = draw(st.one_of(HOSTILE_POSITIONS, HOSTILE_POSITIONS, VALIDISH_POSITIONS))
    arrays = {"positions": positions, "dt": draw(DT)}
    info = draw(INFO)
    if info is not None:
        arrays["info"] = np.array(info)
    for key in draw(st.sets(st.sampled_from(["positions", "dt"]), max_size=1)):
        arrays.pop(key)  # a file that lacks a required array
    return arrays


@settings(FUZZ, max_examples=180)
@given(plan_files())
def test_plan_file_fuzz(arrays):
    with _sandbox() as cwd:
        with open("p.npz", "wb") as f:
            np.savez(f, **arrays)
        _check_main(["execute", "swap-2", "p.npz", "--out", "out"], cwd, {"out"})
        if Path("out").exists():
            names = {p.name for p in Path("out").iterdir()}
            assert {"plan.npz", "report.json"} <= names and not any(n.startswith(".") for n in names)


# ---------------------------------------------------------------- command lines

TEXTS = st.one_of(st.text(max_size=10), st.sampled_from(["", " ", "-1", "nan", "inf", "1e30", "0", "x", "0-100000000", "5-2", "/proc/x", "a\0b"]))
NUMBER_TEXT = st.one_of(
    st.integers(-(2**70), 2**70).map(str),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    TEXTS,
)
SCENARIOS = st.sampled_from(["swap-2", "swap-1", "swap-100000000", "swap-500", "multimodal-1", "nope", "", "x.yaml", "field-3-s99999999999"])


def _opts(pairs: list[tuple[str, str]]) -> list[str]:
    return [x for k, v in pairs for x in (k, v)]


HOSTILE_PAIR = {
    "bench": st.tuples(st.sampled_from(["--seeds", "--timeout", "--workers", "--scenarios", "--planners", "--executor"]), NUMBER_TEXT),
    "dataset": st.tuples(st.sampled_from(["--n", "--workers", "--chunk-size", "--seed", "--world-size", "--empty-fraction"]), NUMBER_TEXT),
    "train": st.tuples(st.sampled_from(["--lr", "--dim", "--steps", "--batch", "--seed", "--threads"]), NUMBER_TEXT),
}


@st.composite
def command_lines(draw) -> list[str]:
    cmd = draw(st.sampled_from(["run", "plan", "execute", "bench", "dataset", "train", "scenarios", "frobnicate"]))
    if cmd in ("run", "plan", "execute"):
        argv = [cmd, draw(SCENARIOS)]
        if cmd == "execute":
            argv.append(draw(st.sampled_from(["missing.npz", "", "p.txt"])))
        argv += ["--planner", draw(st.sampled_from(["straight", "", "nope", "straight"]))] if cmd != "execute" else []
        if cmd == "plan":
            argv += ["-o", draw(st.sampled_from(["out/p.npz", "out/p.txt", "p.csv", "/proc/x.npz", "", "nodir/p.npz"]))]
        keys = ["--seed", "--steps", "--preset", "--prior", "--weights", "--out", "--video"] if cmd != "execute" else ["--out", "--video"]
        if cmd == "run":
            keys += ["--replan-period", "--time-limit"]
        argv += _opts(draw(st.lists(st.tuples(st.sampled_from(keys), NUMBER_TEXT), max_size=3)))
        return argv
    if cmd in HOSTILE_PAIR:
        # A valid bench/dataset/train does minutes of real work: each ends in an option value that is
        # always refused, so these examples exercise option parsing (bench's own checks: test_bench).
        pairs = draw(st.lists(HOSTILE_PAIR[cmd], min_size=1, max_size=3))
        closing = {"bench": ("--timeout", "nan"), "dataset": ("--n", "0"), "train": ("--lr", "0")}[cmd]
        return [cmd, *_opts(pairs), *closing]
    return [cmd, *draw(st.lists(TEXTS, max_size=2))]


@settings(FUZZ, max_examples=400)
@given(command_lines())
def test_command_line_fuzz(argv):
    with _sandbox() as cwd:
        os.mkdir("out")
        _check_main(argv, cwd, {"runs"})
