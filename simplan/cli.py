"""`simplan` command line. Exit status: 0 success, 1 ran but failed (contact or goal missed), 2 bad input.

Bad input always ends in one line on stderr, never a traceback. Planner-owned commands (dataset, train,
...) plug in through the `simplan.commands` entry-point group.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from simplan import limits
from simplan.errors import UserError
from simplan.limits import one_line
from simplan.option_types import option_float, option_int, option_text
from simplan.summary import print_closed_loop_summary, print_run_summary

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT = 0, 1, 2
_COMMANDS = ("run", "plan", "execute", "scenarios", "bench")


class _Parser(argparse.ArgumentParser):
    """argparse, but a usage error is one line (and exit 2) like every other bad input."""

    def error(self, message):
        where = "" if self.prog == "simplan" else f"{self.prog}: "  # (main prints "simplan: error: " first)
        raise UserError(f"{where}{message} (see --help)")

    def _check_value(self, action, value):  # argparse's, with the value quoted as limits.short quotes it
        if action.choices is not None and value not in action.choices:
            choices = ", ".join(map(repr, action.choices))
            raise argparse.ArgumentError(action, f"invalid choice: {limits.short(value)} (choose from {choices})")


def _add_planner_args(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--planner", type=option_text, default=None,
        help="registered planner name, or NAME:key=value,... with its options, e.g. diffusion:keep_clearance=1 "
             "(default: diffusion if installed)",
    )
    p.add_argument(
        "--prior",
        type=option_text,
        default=None,
        help="diffusion prior: none | uniform-sparse:K | prefix-ratio:R | file:PATH | planner:NAME",
    )
    p.add_argument("--steps", type=option_int(1, 10_000), default=None, help="diffusion sampling steps (DDIM)")
    p.add_argument("--preset", type=option_text, default=None, help="planner preset, e.g. fast | paper")
    p.add_argument(
        "--pin-goal",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="diffusion: hold the last waypoint on the goal after every step (default/fast: on; paper: off)",
    )
    p.add_argument(
        "--weights", type=option_text, default=None, help="diffusion weights (PATH.safetensors + PATH.json; default: shipped)"
    )
    p.add_argument("--seed", type=option_int(0, limits.SEED_MAX), default=0, help=f"0..{limits.SEED_MAX}")


def _planner_options(args) -> dict:
    return {
        "prior": args.prior,
        "steps": args.steps,
        "preset": args.preset,
        "weights": args.weights,
        "pin_goal": args.pin_goal,
    }


def _planner_spec(args) -> tuple[str, dict]:
    """(planner name, options) of --planner, a name or NAME:key=value,... (bench's variant syntax,
    e.g. diffusion:keep_clearance=1), with the planner flags (--prior, --steps, ...) added; a flag may
    not give an option the spec gives too."""
    from simplan.api import default_planner
    from simplan.bench import Variant

    options = _planner_options(args)
    if not args.planner:
        return default_planner(), options
    variant = Variant.parse(args.planner)
    if variant.label is not None:
        raise UserError(f"--planner {limits.short(args.planner)}: a label (LABEL=NAME:...) names bench variants only")
    for key, value in variant.options.items():
        if options.get(key) is not None:
            raise UserError(f"--planner {limits.short(args.planner)}: option '{key}' is given by a flag too")
        options[key] = value
    return variant.planner, options


def _prepare_plot(path: str | None, video: str | None, out_dir: Path) -> Path | None:
    """--plot: checked before any work (a picture format, never overwrite, writable); it and --video
    outside the run folder (a --plot o/run.png collided with the folder's own run.png after the run)."""
    from simplan.outputs import check_new_file, check_outside

    check_outside(path, out_dir, "--plot")
    check_outside(video, out_dir, "--video")
    return None if path is None else check_new_file(path, "--plot", (".png", ".svg", ".pdf"))


def _write_run(run, out_dir: Path, plot: Path | None) -> Path:
    """The run folder (report.json, plan.npz, run.png, report.html) and the --plot picture."""
    out_dir = run.save(out_dir, if_taken="sibling")  # checked before the run; changed since → a sibling
    if plot is not None:
        run.plot(plot)
    return out_dir


def _checked_scale(scenario):
    """The scenario, after a warning on stderr if its team is larger than anything measured."""
    if scenario.n_robots > limits.ROBOTS_WARN:
        print(
            f"simplan: warning: {scenario.n_robots} robots is beyond the {limits.ROBOTS_WARN} this project "
            "has measured; planning may be slow and plans poor (docs/input-contract.md)",
            file=sys.stderr,
        )
    return scenario


def _add_picture_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--video", type=option_text, default=None, help="write an mp4 (or .gif) of the execution")
    p.add_argument(
        "--video-renderer",
        choices=("auto", "gl", "matplotlib"),
        default="auto",
        help="who draws --video: MuJoCo's off-screen GL or matplotlib (no GL needed); auto: GL if one works",
    )
    p.add_argument(
        "--plot",
        type=option_text,
        default=None,
        help="also write the run picture here (.png/.svg/.pdf; every run folder gets run.png anyway)",
    )


def _add_safety_arg(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--safety-filter",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="brake and dodge at control rate when a collision is imminent (CBF filter on the PD command); "
        "default: on with --closed-loop, off otherwise (open loop validates the plan itself)",
    )


def _add_timing_arg(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--timing",
        choices=("robots", "release", "groups", "team", "planned", "online"),
        default="robots",
        help="robots (default): each robot at its own pace, coupled where the plan has robots meet (falls "
        "back to the shortest proven of planned/release/team when unproven or slower); release: the team "
        "clock until a robot's last interaction, its own pace after; groups: one clock per group of robots "
        "that ever meet; team: one clock for the whole team; planned: the plan on its own clock, rest to "
        "rest, where that meets the limits (else release/team); online: every robot at its own pace in the "
        "plan's order of passage, simulated forward (for crowds where the robots search gives up; seconds of CPU)",
    )


def cmd_run(args) -> int:
    import simplan
    from simplan.formats.options import scenario_from_args
    from simplan.outputs import fresh_out_dir

    scenario = _checked_scale(scenario_from_args(args))
    planner, options = _planner_spec(args)
    out_dir = fresh_out_dir(args.out, f"{scenario.name}-{planner}-seed{args.seed}")
    plot = _prepare_plot(args.plot, args.video, out_dir)
    run = simplan.run(
        scenario,
        planner,
        seed=args.seed,
        closed_loop=args.closed_loop,
        safety_filter=args.safety_filter,  # None: on in the closed loop, off open loop
        timing=args.timing,
        video=args.video,
        video_renderer=args.video_renderer,
        replan_period=args.replan_period,
        time_limit=args.time_limit,
        replan_on_events=args.replan_on_events,
        log=print,
        **options,
    )
    out_dir = _write_run(run, out_dir, plot)
    (print_closed_loop_summary if run.closed_loop else print_run_summary)(run.report, out_dir)
    return EXIT_OK if run.success else EXIT_FAILED


def cmd_plan(args) -> int:
    import time

    import simplan
    from simplan.formats.options import scenario_from_args
    from simplan.outputs import StagedFile, check_new_file
    from simplan.plan import plan_metrics, save_plan

    scenario = _checked_scale(scenario_from_args(args))
    out = check_new_file(args.output, "-o", (".npz", ".txt"))
    solution = out.suffix.lower() == ".txt"  # a grid solution, else a plan file
    if solution and scenario.grid is None:
        raise UserError(f"-o {limits.short(args.output)}: a .txt grid solution needs a grid map scenario")
    planner, options = _planner_spec(args)
    if solution:  # whether the planner can make one is known from its class: refused before any planning
        from simplan.protocol import plans_grid_solutions
        from simplan.registry import planner_class

        if not plans_grid_solutions(planner_class(planner)):
            raise UserError(
                f"-o {limits.short(args.output)}: planner '{planner}' does not plan on cell centres (its plan is "
                "not grid-aligned), so it cannot be written as a grid solution; use -o PLAN.npz or a grid planner"
            )
    t0 = time.perf_counter()
    plan = simplan.make_plan(scenario, planner, seed=args.seed, **options)
    wall = time.perf_counter() - t0
    with StagedFile(out) as staged:
        if solution:
            from simplan.formats.solution import format_solution

            staged.tmp.write_text(format_solution(plan, scenario.grid))
        else:
            save_plan(plan, staged.tmp)
        out = staged.publish()
    m = plan_metrics(plan, scenario)
    md = m["min_robot_distance_m"]
    print(
        f"{scenario.name} · {planner} · seed {args.seed}: {plan.n_robots} robots × {plan.horizon} waypoints "
        f"in {wall:.2f} s; length mean {m['length_m']['mean']:.2f} m"
        + (f", min distance {md:.3f} m" if md is not None else "")
        + f" → {out}"
    )
    return EXIT_OK


def cmd_execute(args) -> int:
    import simplan
    from simplan.formats.options import is_solution_file, scenario_and_solution_plan, scenario_from_args
    from simplan.outputs import fresh_out_dir
    from simplan.plan import coordinate_bound, load_plan

    if is_solution_file(args.plan):
        scenario, plan = scenario_and_solution_plan(args)
        _checked_scale(scenario)
    else:
        scenario = _checked_scale(scenario_from_args(args))
        plan = load_plan(args.plan, n_robots=scenario.n_robots, coord_max=coordinate_bound(scenario))
    out_dir = fresh_out_dir(args.out, f"{scenario.name}-{Path(args.plan).stem}-execute")
    plot = _prepare_plot(args.plot, args.video, out_dir)
    run = simplan.execute(scenario, plan, safety_filter=bool(args.safety_filter), timing=args.timing, video=args.video,
                          video_renderer=args.video_renderer, label=f"file:{limits.short(args.plan)}")  # fmt: skip
    out_dir = _write_run(run, out_dir, plot)
    print_run_summary(run.report, out_dir)
    return EXIT_OK if run.success else EXIT_FAILED


def cmd_scenarios(args) -> int:
    from simplan.scenario import builtin, builtin_names

    for name in builtin_names():
        s = builtin(name)
        print(f"{name:18s} {s.n_robots:3d} robots  {len(s.obstacles)} obstacles")
    print(
        "swap-N works for any N ≥ 2, field-N-sSEED for seeded random obstacle fields (1 ≤ N ≤ 12);\n"
        "or pass a path to a YAML scenario file (see README)."
    )
    return EXIT_OK


def cmd_bench(args) -> int:
    from simplan.bench import Variant, check_request, parse_seeds, run_bench, write_plots, write_tables
    from simplan.executors import executor_from_args
    from simplan.run_page import write_bench_page

    scenarios = [s for s in args.scenarios.split(",") if s]
    variants = []
    for v in filter(None, args.planners.split(";")):
        variants += Variant.parse_grid(v)  # each at most limits.VARIANTS_MAX
        if len(variants) > limits.VARIANTS_MAX:
            raise UserError(f"--planners: more than {limits.VARIANTS_MAX:,} variants in one bench")
    from simplan.registry import planner_names

    names = planner_names()
    for v in variants:
        if v.planner not in names:
            raise UserError(f"unknown planner {limits.short(v.planner)} (choices: {', '.join(names)})")
    out = Path(args.out)
    seeds = parse_seeds(args.seeds)
    check_request(scenarios, variants, out, len(seeds))  # before an executor (a Ray cluster) is started
    with executor_from_args(args) as executor:
        rows = run_bench(scenarios, variants, seeds, out, timeout_s=args.timeout, executor=executor)
    csv_path, md_path = write_tables(rows, out)
    page = write_bench_page(rows, write_plots(rows, out), out)
    print(md_path.read_text())
    print(f"wrote {csv_path}, {md_path} and {page} (cells kept in {out / 'cells'}; rerun to resume)")
    return EXIT_OK


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The full parser; with `command`, planner-owned commands other than that one are stubs (not
    imported: `train` alone costs torch's start-up on every invocation)."""
    from simplan import __version__
    from simplan.executors import add_executor_args
    from simplan.formats.options import add_map_args
    from simplan.registry import command_names, command_plugins

    parser = _Parser(prog="simplan", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"simplan {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    p = sub.add_parser("run", help="plan, time, execute in MuJoCo, report (and video)")
    p.add_argument(
        "scenario", help="builtin name (see `simplan scenarios`), YAML file, MAP.map (with --scen) or MAP.map@SCEN.scen:N"
    )
    _add_planner_args(p)
    p.add_argument(
        "--out", type=option_text, default=None, help="output folder (default runs/<scenario>-<planner>-seed<S>)"
    )
    _add_picture_args(p)
    p.add_argument(
        "--closed-loop",
        action="store_true",
        help="replan from the simulated state every --replan-period (the last plan is the prior)",
    )
    p.add_argument(
        "--replan-period",
        type=option_float(0.05, 60.0),
        default=1.0,
        help="closed loop: sim seconds between replans (0.05..60)",
    )
    p.add_argument(
        "--time-limit",
        type=option_float(0.0, limits.SIM_SECONDS_MAX, open_lo=True),
        default=60.0,
        help=f"closed loop: give up after this sim time (at most {limits.SIM_SECONDS_MAX:g} s)",
    )
    p.add_argument(
        "--replan-on-events",
        action="store_true",
        help="closed loop: also replan right after each scenario event",
    )
    _add_safety_arg(p)
    add_map_args(p)
    _add_timing_arg(p)
    p.set_defaults(func=cmd_run)

    p = sub.add_parser("plan", help="plan only, write plan.npz (or a grid solution .txt on grid maps)")
    p.add_argument("scenario")
    add_map_args(p)
    p.add_argument("-o", "--output", type=option_text, required=True, help="plan file to write (.npz)")
    _add_planner_args(p)
    p.set_defaults(func=cmd_plan)

    p = sub.add_parser("execute", help="validate any plan file (or MAPF grid solution) in physics")
    p.add_argument("scenario")
    add_map_args(p, solution=True)
    p.add_argument(
        "plan",
        type=option_text,
        help=".npz with positions (N, T, 2) metres and dt seconds, or a grid solution on a map "
        "(.txt 'Agent 0:(x,y)->…' or LaCAM log, .csv, .yaml; see docs/mapf.md)",
    )
    p.add_argument("--out", type=option_text, default=None)
    _add_picture_args(p)
    _add_safety_arg(p)
    _add_timing_arg(p)
    p.set_defaults(func=cmd_execute)

    p = sub.add_parser("scenarios", help="list builtin scenarios")
    p.set_defaults(func=cmd_scenarios)

    p = sub.add_parser("bench", help="scenarios × planners × seeds → one table (resumable)")
    p.add_argument("--scenarios", default="swap-4,swap-6,swap-8,swap-10,obstacle-swap-4,obstacle-swap-6")
    p.add_argument(
        "--planners",
        default="straight;diffusion",
        help="';'-separated variants: NAME or NAME:key=value,key=value or LABEL=NAME:key=value; "
        "key=A|B|C sweeps values (several such keys: every combination)",
    )
    p.add_argument("--seeds", default="0-4", help="A-B or a comma list")
    add_executor_args(p)
    p.add_argument(
        "--out", type=option_text, default="runs/bench", help="folder for cells/, results.csv, results.md"
    )
    p.add_argument(
        "--timeout",
        type=option_float(0.0, 86_400.0, open_lo=True),
        default=600.0,
        help="seconds per cell before it is recorded failed",
    )
    p.set_defaults(func=cmd_bench)

    wanted = None if command is None or command.startswith("-") else {command}
    for add in command_plugins(wanted):
        add(sub)
    for name in command_names():
        if name not in sub.choices:
            sub.add_parser(name, help=f"see `simplan {name} --help`")
    return parser


def main(argv: list[str] | None = None) -> int:
    from simplan.startup import start

    start()  # the thread policy, before any command loads numpy's or torch's pools
    argv = sys.argv[1:] if argv is None else list(argv)
    try:
        if not argv:
            from simplan.registry import command_names

            commands = ", ".join(_COMMANDS + tuple(command_names()))
            raise UserError(f"usage: simplan COMMAND [options], COMMAND one of {commands} (see --help)")
        parser = build_parser(argv[0])
        args = parser.parse_args(argv)
        if not getattr(args, "func", None):
            raise UserError("usage: simplan COMMAND [options] (see --help)")
        return int(args.func(args))
    except UserError as e:
        print(f"simplan: error: {one_line(str(e))}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("simplan: interrupted", file=sys.stderr)
        return 130
    except MemoryError:  # within every input bound, yet more than this machine has: say so, no traceback
        print("simplan: error: out of memory (the input is within simplan's bounds, but too large for the "
              "memory available here: docs/input-contract.md)", file=sys.stderr)  # fmt: skip
        return 1


if __name__ == "__main__":
    sys.exit(main())
