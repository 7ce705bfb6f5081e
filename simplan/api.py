"""The public Python API: scenario → plan → reference → execution, as a few calls.

    import simplan
    scenario = simplan.load_scenario("swap-8")              # builtin, YAML path, dict, or make_scenario(...)
    run = simplan.run(scenario, planner="diffusion", preset="fast", seed=0)
    print(run.success, run.report["execution"]["min_robot_distance_m"])
    run.save("runs/swap-8")                                 # report.json, plan.npz, run.png, report.html
    run.plot("swap-8.png"); run.animate("swap-8.gif")       # pictures without any GL

Bad input raises `simplan.UserError` with the same one-line message the CLI prints before exit 2.
The CLI (`simplan run/plan/execute`) is a thin layer over these functions.
"""

from __future__ import annotations

import inspect
import sys
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from simplan import limits
from simplan.errors import UserError
from simplan.limits import short
from simplan.plan import Plan
from simplan.results import Animation, Run
from simplan.scenario import Scenario

if TYPE_CHECKING:  # mujoco and matplotlib load only when a run or a figure needs them
    from numpy.typing import ArrayLike

    from simplan.timing import Reference

__all__ = [
    "Animation",
    "Run",
    "execute",
    "load_scenario",
    "make_plan",
    "make_scenario",
    "planner_names",
    "run",
    "scenario_names",
    "time_plan",
]

VIDEO_RENDERERS = ("auto", "gl", "matplotlib")
_NO_GL = ("disable", "disabled", "off", "false", "0")  # MUJOCO_GL values that mean: no rendering


# ---------------------------------------------------------------- scenarios and planners


def load_scenario(spec: str | Path | dict | Scenario) -> Scenario:
    """A scenario from a builtin name (`swap-8`, `field-6-s0`, ...), a YAML file path, a dict in the YAML
    schema, or a `Scenario` (returned as is). Every field is validated; bad input raises UserError."""
    from simplan import scenario as scenarios

    if isinstance(spec, Scenario):
        return spec
    if isinstance(spec, dict):
        spec = _plain(spec)
        return scenarios.scenario_from_dict(spec, source=_where(spec.get("name", "scenario")))
    if not isinstance(spec, (str, Path)):
        raise UserError(f"scenario: expected a name, a YAML path, a dict or a Scenario, got {type(spec).__name__}")
    from simplan.loaders import load_scenario as load_spec

    return load_spec(spec)


def make_scenario(
    starts: ArrayLike,
    goals: ArrayLike,
    *,
    obstacles: list[dict] | tuple = (),
    robot_radius: float = 0.3,
    limits: dict | None = None,
    events: list[dict] | None = None,
    name: str = "custom",
) -> Scenario:
    """A scenario built in code, validated exactly like a YAML file.

    starts, goals: (N, 2) metres. obstacles: dicts like `{"type": "circle", "center": [0, 0], "radius": 1}`
    or `{"type": "box", "center": [x, y], "size": [w, h], "yaw": 0}` (or Circle/Box objects).
    limits: `{"v_max": 1.0, "a_max": 2.0, "j_max": 10.0}` (any subset). events: the YAML `events:` list.
    """
    where = _where(name)
    try:
        s, g = np.asarray(starts, float), np.asarray(goals, float)
    except (TypeError, ValueError):
        raise UserError(f"{where}: starts and goals must be (N, 2) numbers") from None
    if s.ndim != 2 or s.shape[-1] != 2 or s.shape != g.shape:
        raise UserError(f"{where}: starts and goals must both be (N, 2), got {s.shape} and {g.shape}")
    if isinstance(obstacles, (list, tuple)):  # anything else is refused by the schema ("must be a list")
        obstacles = [o.to_dict() if hasattr(o, "to_dict") else o for o in obstacles]
    data: dict[str, Any] = {
        "name": name,
        "robot_radius": robot_radius,
        "robots": [{"start": a.tolist(), "goal": b.tolist()} for a, b in zip(s, g)],
        "obstacles": obstacles,
    }
    if limits is not None:  # as given: limits=5 was dict()'s TypeError, the schema names the field
        data["limits"] = limits
    if events is not None:
        data["events"] = events
    return load_scenario(data)


def _plain(value, depth: int = 0):
    """Numbers and arrays from numpy as the YAML schema's plain numbers and lists: a scenario computed in
    code (robot_radius=np.float32(0.3), a center that is an array) was refused as "expected a number"."""
    if depth > 50:
        raise UserError("scenario: nested more than 50 levels deep")
    if isinstance(value, dict):
        return {k: _plain(v, depth + 1) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v, depth + 1) for v in value]
    if isinstance(value, np.ndarray):
        if value.size > 10 * limits.ROBOTS_MAX:  # no scenario field holds more numbers than robots' lists
            return value  # left as is: the schema refuses it by its type, without listing it
        return _plain(value.tolist(), depth + 1)
    if isinstance(value, np.generic):
        return value.item()
    return value


def scenario_names() -> list[str]:
    """Builtin scenario names (swap-N works for any N ≥ 2, field-N-sS for seeded random fields)."""
    from simplan.scenario import builtin_names

    return builtin_names()


def planner_names() -> list[str]:
    """Names of the installed planners (entry-point group `simplan.planners`)."""
    from simplan.registry import planner_names as names

    return names()


def default_planner() -> str:
    """`diffusion` when installed, else `straight`."""
    return "diffusion" if "diffusion" in planner_names() else "straight"


def _planner(planner, options: dict):
    """A planner object from a registered name (with options) or a ready object with `.plan()`."""
    from simplan.registry import make_planner

    if planner is None:
        planner = default_planner()
    if isinstance(planner, str):
        try:
            return planner, make_planner(planner, **options)
        except TypeError as e:  # an option this planner does not take
            raise UserError(f"planner '{planner}': {str(e).splitlines()[0]}") from None
    if not callable(getattr(planner, "plan", None)):
        raise UserError(f"planner: expected a registered name or an object with .plan(), got {planner!r:.60}")
    if options:
        raise UserError(f"planner options {sorted(options)} need a planner name, not an object")
    return getattr(planner, "name", type(planner).__name__), planner


def _seed(seed) -> int:
    from simplan import fields, limits

    return fields.integer(int(seed) if isinstance(seed, np.integer) else seed, "seed", 0, limits.SEED_MAX)


def _flag(value, name: str, none: bool = False):
    """A yes/no argument: True or False (numpy's too; None where `none`). bool("no") is True: a
    safety_filter="no" ran the filter."""
    if isinstance(value, (bool, np.bool_)) or (none and value is None):
        return None if value is None else bool(value)
    raise UserError(f"{name}: expected True or False{' (or None)' if none else ''}, got {short(value)}")


def _timing(timing) -> str:
    """The timing method, checked before any planning (simplan.timing refused it only after the plan)."""
    from simplan.timing import TIMINGS

    if not isinstance(timing, str) or timing not in TIMINGS:
        raise UserError(f"unknown timing {short(timing)} (choices: {', '.join(TIMINGS)})")
    return timing


def _where(name) -> str:
    """A scenario name as the prefix of its error messages: as it is when short and printable, else quoted
    in bounded form (it is data: '<x>\n: name: contains control characters' spanned two lines)."""
    return name if isinstance(name, str) and name.isprintable() and 0 < len(name) <= 60 else short(name)


def make_plan(scenario: Scenario | str | dict, planner: str | Any = None, *, seed: int = 0, **options) -> Plan:
    """Plan with a registered planner (by name, with its options, e.g. `preset="fast"`, `prior="none"`)
    or any object with `.plan(scenario, seed=)`. The planner's own facts are in `plan.info`."""
    return _timed_plan(load_scenario(scenario), planner, _seed(seed), options)[0]


def _timed_plan(scenario: Scenario, planner, seed: int, options: dict) -> tuple[Plan, float, str]:
    from simplan import pipeline

    label, p = _planner(planner, options)
    plan, wall = pipeline.make_plan(scenario, p, seed=seed)
    return plan, wall, label


def time_plan(plan: Plan, scenario: Scenario | str | dict, **options) -> Reference:
    """The plan time-parameterised with ruckig within the scenario's limits: a `simplan.timing.Reference`
    on one team clock at the control rate (options go to `simplan.timing.time_plan`)."""
    from simplan import timing
    from simplan.plan import check_bounds, coordinate_bound

    scenario = load_scenario(scenario)
    if not isinstance(plan, Plan):
        raise UserError(f"plan: expected a simplan Plan, got {type(plan).__name__}")
    allowed = [k for k in inspect.signature(timing.time_plan).parameters if k not in ("plan", "limits")]
    unknown = sorted(set(options) - set(allowed))
    if unknown:  # bogus=1 was Python's TypeError
        raise UserError(f"time_plan: unknown option {short(unknown[0])} (options: {', '.join(allowed)})")
    if "timing" in options:
        _timing(options["timing"])
    if "control_dt" in options:  # 1e-9 asks for 10^10 samples a plan second
        from simplan import fields

        fields.number(options["control_dt"], "time_plan: control_dt", 0.001, 1.0)
    return timing.time_plan(check_bounds(plan, coordinate_bound(scenario)), scenario.limits, **options)


# ---------------------------------------------------------------- running


def run(
    scenario: Scenario | str | dict,
    planner: str | Any = None,
    *,
    seed: int = 0,
    closed_loop: bool = False,
    safety_filter: bool | None = None,
    timing: str = "robots",
    video: str | Path | None = None,
    video_renderer: str = "auto",
    progress: bool = True,
    replan_period: float = 1.0,
    time_limit: float = 60.0,
    replan_on_events: bool = False,
    log: Callable[[str], None] | None = None,
    **options,
) -> Run:
    """Plan, time, execute in MuJoCo and report — open loop (the default) or closed loop.

    planner: a registered name (default: diffusion) or an object with `.plan(scenario, seed=)`;
    **options go to the named planner (preset, prior, steps, weights, pin_goal, ...).
    closed_loop: replan from the simulated state every `replan_period` sim seconds until every working
    robot is at its goal or `time_limit` passes (`replan_on_events`: also right after each event).
    safety_filter: the CBF safety layer at control rate (default: on in the closed loop, off open loop).
    timing: simplan.timing's method (robots | groups | team), also for every closed-loop reference.
    video: an .mp4/.gif path, rendered with MuJoCo's GL when it works, else drawn with matplotlib
    (`video_renderer` = auto | gl | matplotlib). progress: tqdm bars (widgets in notebooks).
    log: called with one line per closed-loop replan (default: printed to stderr when `progress`).
    """
    scenario = load_scenario(scenario)
    seed, timing = _seed(seed), _timing(timing)
    closed_loop, safety_filter = _flag(closed_loop, "closed_loop"), _flag(safety_filter, "safety_filter", none=True)
    progress, replan_on_events = _flag(progress, "progress"), _flag(replan_on_events, "replan_on_events")
    video_path, renderer = _prepare_video(video, video_renderer)
    if log is not None and not callable(log):  # log=5 was a TypeError at the first replan
        raise UserError(f"log: expected a function of one line (or None), got {short(log)}")
    if closed_loop:
        log = log if log is not None else _progress_log(progress)
        return _closed_loop(scenario, planner, seed, options, safety_filter is not False, video_path,
                            renderer, progress, replan_period, time_limit, replan_on_events, log, timing)  # fmt: skip
    plan, wall, label = _timed_plan(scenario, planner, seed, options)
    return _execute(scenario, plan, label, seed, wall, bool(safety_filter), video_path, renderer, progress, timing)


def execute(
    scenario: Scenario | str | dict,
    plan: Plan | str | Path,
    *,
    safety_filter: bool = False,
    timing: str = "robots",
    video: str | Path | None = None,
    video_renderer: str = "auto",
    progress: bool = True,
    label: str | None = None,
) -> Run:
    """Validate any plan (a Plan or a plan.npz path) in physics: time it, execute it, report.

    label: the report's `planner` when the plan's own info names none (default: `file:PATH` or `plan`)."""
    from simplan.plan import check_bounds, coordinate_bound, load_plan

    scenario, timing = load_scenario(scenario), _timing(timing)
    safety_filter, progress = _flag(safety_filter, "safety_filter"), _flag(progress, "progress")
    if label is not None and not (isinstance(label, str) and label.isprintable() and 0 < len(label) <= 200):
        raise UserError(f"label: expected a printable name of at most 200 characters, got {short(label)}")
    if isinstance(plan, (str, Path)):
        label = label or f"file:{plan}"
        plan = load_plan(plan, n_robots=scenario.n_robots, coord_max=coordinate_bound(scenario))
    if not isinstance(plan, Plan):
        raise UserError(f"plan: expected a simplan Plan or a .npz path, got {type(plan).__name__}")
    if plan.n_robots != scenario.n_robots:
        raise UserError(f"plan has {plan.n_robots} robots, the scenario has {scenario.n_robots}")
    plan = check_bounds(plan, coordinate_bound(scenario))  # a Plan made in code: a plan file's bounds
    _warn_off_start(plan, scenario)
    video_path, renderer = _prepare_video(video, video_renderer)
    label = plan.info.get("planner", label or "plan")
    return _execute(scenario, plan, label, plan.info.get("seed"), None, bool(safety_filter), video_path,
                    renderer, progress, timing)  # fmt: skip


def _execute(scenario, plan, label, seed, wall, safety, video_path, renderer, progress, timing="robots") -> Run:
    from simplan import pipeline
    from simplan.feasibility import check_plan, describe
    from simplan.outcome import build_report

    # (the plan has met a plan file's bounds where it came in: pipeline.make_plan, execute, load_plan)
    check = check_plan(plan.positions, scenario, plan.dt)
    if not check["feasible"]:  # said before executing; execution still runs, for diagnosis
        print(f"{scenario.name}: {describe(check)}; executing it anyway for diagnosis", file=sys.stderr)

    with _gl_staged(video_path, renderer) as staged:
        reference, execution = pipeline.time_and_execute(
            scenario, plan, video=staged and staged.tmp, progress=progress, safety_filter=safety, timing=timing
        )
        gl_video = staged and staged.publish()
    report = build_report(scenario, label, seed, plan=plan, plan_wall_s=wall, video=gl_video, check=check,
                          **pipeline.stages(reference, execution, scenario, plan))  # fmt: skip
    result = Run(scenario, plan, reference, execution, report)
    if video_path is not None and renderer == "matplotlib":
        result.report["video"] = str(result.animate(video_path, progress=progress).path)
    return result


def _warn_off_start(plan: Plan, scenario: Scenario, tolerance_m: float = 0.1) -> None:
    """Say so when a plan does not start at the scenario's starts (beyond the goal tolerance): the robots
    start there, so it is likely a plan for another scenario (it used to run silently, "goals reached 0/2")."""
    err = np.linalg.norm(plan.positions[:, 0] - scenario.starts, axis=-1)
    i = int(np.argmax(err))
    if err[i] > tolerance_m:
        print(f"{scenario.name}: warning: the plan starts {err[i]:.3g} m from robot {i}'s start "
              f"({int((err > tolerance_m).sum())} of {len(err)} robots off); is it a plan for this scenario?",
              file=sys.stderr)  # fmt: skip


def _closed_loop(scenario, planner, seed, options, safety, video_path, renderer, progress, replan_period,
                 time_limit, replan_on_events, log, timing="robots") -> Run:  # fmt: skip
    from simplan import fields, limits
    from simplan.loop import LoopConfig, run_closed_loop

    # the CLI's bounds (--replan-period 0.05..60, --time-limit up to limits.SIM_SECONDS_MAX)
    replan_period = fields.number(replan_period, "replan_period", 0.05, 60.0)
    time_limit = fields.number(time_limit, "time_limit", positive=True, hi=limits.SIM_SECONDS_MAX)
    label, p = _planner(planner, options)
    config = LoopConfig(replan_period=replan_period, time_limit=time_limit,
                        replan_on_events=bool(replan_on_events), safety_filter=safety, timing=timing)  # fmt: skip
    with _gl_staged(video_path, renderer) as staged:
        loop = run_closed_loop(scenario, p, config, seed=seed, video=staged and staged.tmp, log=log)
        if loop.first_plan is None:
            raise UserError("closed loop: nothing to plan (every robot already at its goal or stopped)")
        if staged:
            loop.report["video"] = str(staged.publish())
    loop.report["planner"] = label
    result = Run(scenario, loop.first_plan, loop.first_reference, loop.execution, loop.report)
    if video_path is not None and renderer == "matplotlib":
        result.report["video"] = str(result.animate(video_path, progress=progress).path)
    return result


def _gl_staged(video_path: Path | None, renderer: str | None):
    """The GL video is written under a temporary name and published when finished (never half a file
    under the user's name); matplotlib videos are staged by `Run.animate` itself."""
    from contextlib import nullcontext

    from simplan.outputs import StagedFile

    return StagedFile(video_path) if video_path is not None and renderer == "gl" else nullcontext()


def _progress_log(progress: bool):
    if not progress:
        return None
    return lambda line: print(line, file=sys.stderr)


def _prepare_video(video, renderer: str) -> tuple[Path | None, str | None]:
    """Check the video path up front (never overwrite) and choose who draws it: MuJoCo GL or matplotlib.

    GL is only possible when MUJOCO_GL can still be chosen (before mujoco is imported) or was chosen."""
    from simplan.outputs import check_new_file
    from simplan.render import INSTALL_HINT, check_gl_env, gl_works, select_gl_backend

    if renderer not in VIDEO_RENDERERS:
        raise UserError(f"video renderer {str(renderer)[:40]!r}: choose one of {', '.join(VIDEO_RENDERERS)}")
    chosen = check_gl_env()  # mujoco refuses a bad MUJOCO_GL at import, even headless
    if video is None:
        return None, None
    path = check_new_file(str(video), "video", (".mp4", ".gif"))
    if renderer == "matplotlib":
        return path, "matplotlib"
    if chosen and chosen not in _NO_GL:  # the user's backend, tried before the run: its failure came at the
        # first frame, after planning (MUJOCO_GL=egl with PYOPENGL_PLATFORM=osmesa, glfw without a display)
        if renderer == "gl":
            select_gl_backend(required=True)  # one line: "MUJOCO_GL=… is set but cannot render here …"
            return path, "gl"
        if gl_works(chosen):
            return path, "gl"
    if not chosen and "mujoco" not in sys.modules and select_gl_backend(required=False):
        return path, "gl"
    if renderer == "gl" and chosen:
        raise UserError(f"video renderer 'gl': MUJOCO_GL={chosen} turns rendering off; unset it or use 'matplotlib'")
    if renderer == "gl":
        raise UserError(INSTALL_HINT if "mujoco" not in sys.modules else
                        "video renderer 'gl': mujoco was imported before MUJOCO_GL was chosen; "
                        "set MUJOCO_GL=egl (or osmesa) before importing simplan, or use 'matplotlib'")  # fmt: skip
    why = (f"MUJOCO_GL={chosen}" + (" cannot render here" if chosen not in _NO_GL else "") if chosen
           else "no off-screen GL works" if "mujoco" not in sys.modules
           else "mujoco was loaded before a GL was chosen")  # fmt: skip
    print(f"simplan: {why}; drawing the video with matplotlib", file=sys.stderr)
    return path, "matplotlib"
