"""`simplan bench`: scenarios × planners × seeds through the same pipeline and physics → one table.

Each cell (scenario, planner variant, seed) runs plan → time → execute in a worker (a local process or a
Ray task, see simplan.executors; scenarios travel by value) and the driver saves its full report, with
the machine that computed it, as `cells/<key>.json` (atomically); finished cells are kept, so an
interrupted bench resumes where it stopped, with either executor. A planner that raises or runs past the
time limit, or a worker that dies on every attempt, is recorded as a failed cell and the bench goes on.
The table (CSV + markdown) and the plots are recomputed from the saved cell reports
(simplan.bench_tables; its names are importable from here too).
"""

from __future__ import annotations

import contextlib
import hashlib
import itertools
import json
import math
import os
import re
import signal
import time
from dataclasses import dataclass, field
from pathlib import Path

from simplan import limits
from simplan.bench_tables import aggregate, row_from_report, write_plots, write_tables  # noqa: F401
from simplan.errors import UserError
from simplan.executors import ClusterBar, LocalExecutor, Lost
from simplan.limits import short
from simplan.plan import json_default


@dataclass(frozen=True)
class Variant:
    """A planner with fixed options, under a label (e.g. diffusion with prior uniform-sparse:30)."""

    planner: str
    options: dict = field(default_factory=dict)
    label: str | None = None

    @property
    def name(self) -> str:
        if self.label:
            return self.label
        opts = ",".join(f"{k}={v}" for k, v in sorted(self.options.items()))
        return f"{self.planner}[{opts}]" if opts else self.planner

    @staticmethod
    def parse(text: str) -> Variant:
        """'diffusion', 'diffusion:prior=uniform-sparse:6,steps=50' or 'orca-bias=orca:bias=0.3'."""
        label = None
        if "=" in text.split(":", 1)[0]:
            label, text = text.split("=", 1)
        planner, _, rest = text.partition(":")
        options = {}
        for item in filter(None, re.split(r",(?=[a-z_]+=)", rest)):
            key, sep, value = item.partition("=")
            if not sep:
                raise UserError(f"planner variant '{text}': options are key=value, got '{item}'")
            if key in options:  # the last one used to win silently (as duplicate YAML keys did)
                raise UserError(f"planner variant '{text}': option '{key}' given twice")
            options[key] = _number(value)
        return Variant(planner, options, label)

    @staticmethod
    def parse_grid(text: str) -> list[Variant]:
        """Like parse, but an option may list values with '|': one variant per combination, e.g.
        'diffusion:steps=25|50,preset=fast|default' → four, named diffusion[preset=fast,steps=25], …
        (a labelled grid 'abl=diffusion:steps=25|50' → abl[steps=25], abl[steps=50])."""
        base = Variant.parse(text)
        axes = {k: v.split("|") for k, v in base.options.items() if isinstance(v, str) and "|" in v}
        if not axes:
            return [base]
        for k, values in axes.items():
            if not all(values):
                raise UserError(f"planner variant {short(text)}: empty value in {k}={short('|'.join(values))}")
        count = math.prod(len(v) for v in axes.values())  # before any is made: 4 axes of 100 were 10⁸ (8 GB)
        if count > limits.VARIANTS_MAX:
            raise UserError(
                f"planner variant {short(text)}: its sweeps make {count:,} variants; at most {limits.VARIANTS_MAX:,} in one bench"
            )
        out = []
        for combo in itertools.product(*axes.values()):
            options = base.options | {k: _number(v) for k, v in zip(axes, combo)}
            tag = ",".join(f"{k}={v}" for k, v in zip(axes, combo))
            out.append(Variant(base.planner, options, f"{base.label}[{tag}]" if base.label else None))
        return out


def _number(value: str):
    return int(value) if value.lstrip("-").isdigit() else value


def parse_seeds(text: str) -> list[int]:
    """'0-9' or '0,3,5': non-negative, at most limits.SEED_MAX, at most limits.SEEDS_MAX of them."""

    bad = UserError(f"--seeds {short(text)}: expected A-B (A ≤ B) or a comma list of whole numbers ≥ 0")
    parts = text.split("-") if "-" in text else text.split(",")
    if len(text) > 100_000 or not all(p.strip().isdigit() and len(p.strip()) <= 20 for p in parts):
        raise bad
    nums = [int(p) for p in parts]
    if "-" in text:
        if len(nums) != 2 or nums[0] > nums[1]:
            raise bad
        count = nums[1] - nums[0] + 1
    else:
        count = len(nums)
    if max(nums) > limits.SEED_MAX:
        raise UserError(f"--seeds {short(text)}: seeds must be in 0..{limits.SEED_MAX}")
    if count > limits.SEEDS_MAX:
        raise UserError(f"--seeds {short(text)}: {count} seeds; at most {limits.SEEDS_MAX} in one bench")
    seeds = list(range(nums[0], nums[1] + 1)) if "-" in text else nums
    if len(set(seeds)) != len(seeds):
        raise UserError(f"--seeds {short(text)}: a seed is listed twice")
    return seeds


SPEC_NAME = "bench.json"  # what a bench folder holds: its tables belong to this spec only


def check_request(scenarios: list[str], variants: list[Variant], out_dir: Path, n_seeds: int = 1) -> None:
    """Everything a bench needs, checked before any cell runs: non-empty lists, at most BENCH_CELLS_MAX
    cells, known scenarios, planners that accept their options, an output folder that is a folder,
    writable, and not another bench's."""
    from simplan.limits import check_path
    from simplan.loaders import load_scenario
    from simplan.outputs import check_writable
    from simplan.registry import make_planner

    if not scenarios:
        raise UserError("--scenarios: empty list")
    if not variants:
        raise UserError("--planners: empty list")
    cells = len(scenarios) * len(variants) * n_seeds
    if cells > limits.BENCH_CELLS_MAX:
        raise UserError(
            f"{len(scenarios)} scenarios × {len(variants)} planner variants × {n_seeds} seeds = {cells:,} cells; "
            f"at most {limits.BENCH_CELLS_MAX:,} in one bench"
        )
    twice = next((s for i, s in enumerate(scenarios) if s in scenarios[:i]), None)
    if twice is not None:  # one set of cells, counted twice in the table ("seeds 2" for one seed)
        raise UserError(f"--scenarios: {short(twice)} is listed twice")
    for s in scenarios:
        load_scenario(s)
    names = [v.name for v in variants]
    for v in variants:
        try:
            make_planner(v.planner, **v.options)  # a bad option is bad input, not a failed cell
        except UserError as e:
            raise UserError(f"--planners {short(v.name)}: {e}") from None
    out_dir = check_path(out_dir, "--out")
    if out_dir.exists() and not out_dir.is_dir():
        raise UserError(f"--out {short(out_dir)} is a file, not a folder")
    check_writable(out_dir / "cells" / "x.json", "--out")
    stamp = out_dir / SPEC_NAME
    if out_dir.is_dir() and not stamp.is_file() and not (out_dir / "cells").is_dir():
        # not a bench's folder (a bench writes both first): its results.md, results.csv and bench.html
        # were replaced by the bench's own tables
        theirs = sorted(p.name for p in itertools.islice(out_dir.iterdir(), 100))
        if theirs:
            raise UserError(
                f"--out {short(out_dir)} holds files that are not a bench's ({short(', '.join(theirs[:3]))}); "
                "bench into a new or empty folder"
            )
    spec = {"scenarios": scenarios, "planners": sorted(names)}
    if stamp.is_file():
        try:
            old = json.loads(stamp.read_text())
        except (OSError, ValueError):
            old = None
        if old != spec:
            raise UserError(
                f"--out {short(out_dir)} holds a bench of other scenarios or planners; rerun it with the same "
                "ones to resume, or pick another folder"
            )


def write_spec(scenarios: list[str], variants: list[Variant], out_dir: Path) -> None:
    out_dir.mkdir(parents=True, exist_ok=True)
    tmp = out_dir / f".{SPEC_NAME}.tmp"
    tmp.write_text(json.dumps({"scenarios": scenarios, "planners": sorted(v.name for v in variants)}))
    os.replace(tmp, out_dir / SPEC_NAME)


CELL_KEY_MAX = 200  # characters of a cell file's name before `.json` (file names stop at 255 bytes)


def cell_key(scenario: str, variant: Variant, seed: int) -> str:
    """The cell's file name: scenario, variant and seed made file-name-safe. A longer key (a scenario
    named by a long path) is cut and ends in a hash of the whole, so it still names one cell only."""
    raw = f"{scenario}__{variant.name}__seed{seed}"
    key = re.sub(r"[^A-Za-z0-9_.=+-]+", "_", raw)
    if len(key) <= CELL_KEY_MAX:
        return key
    digest = hashlib.sha256(raw.encode("utf-8", "surrogateescape")).hexdigest()[:16]
    return f"{key[: CELL_KEY_MAX - 17]}-{digest}"


class _Timeout(Exception):
    pass


def _alarm(signum, frame):
    raise _Timeout()


_WARMED: set[str] = set()  # variants this worker process has already planned once


def run_cell(scenario, scenario_spec: str, variant: Variant, seed: int, timeout_s: float) -> dict:
    """Worker: one full pipeline run of a loaded Scenario; never raises (failures become the cell's
    `error`). `scenario_spec` is the name the cell is saved under.

    Plan times are steady-state: the first cell of each variant in a worker process is planned once
    untimed first (torch's one-time start-up, ~1 s, would otherwise land on whichever cell came first;
    planners are deterministic, so the timed plan is the same plan)."""
    from simplan.startup import apply_thread_policy

    apply_thread_policy()  # a worker process: one thread per pool unless the user said otherwise
    from simplan import pipeline
    from simplan.machine import machine_info
    from simplan.outcome import build_report

    t0 = time.perf_counter()
    old = signal.signal(signal.SIGALRM, _alarm)
    signal.setitimer(signal.ITIMER_REAL, timeout_s)
    try:
        if variant.name not in _WARMED:
            pipeline.make_plan(scenario, variant.planner, seed=seed, **variant.options)
            _WARMED.add(variant.name)
        plan, wall = pipeline.make_plan(scenario, variant.planner, seed=seed, **variant.options)
        stages = pipeline.execute_plan(scenario, plan)
        report = build_report(scenario, variant.name, seed, plan=plan, plan_wall_s=wall, **stages)
        report["error"] = None
    except _Timeout:
        report = {"error": f"timed out after {timeout_s:.0f} s"}
    except Exception as e:  # a planner bug must not lose the other cells
        report = {"error": f"{type(e).__name__}: {str(e).splitlines()[0] if str(e) else ''}"}
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)
    report.update(
        scenario=scenario_spec,
        planner=variant.name,
        seed=seed,
        machine=machine_info(),
        cell_seconds=time.perf_counter() - t0,
    )
    return report


# Keys that hold wall-clock measurements: the only ones in which two runs of a cell may differ.
_WALL_KEYS = ("cell_seconds", "network_seconds", "real_time_factor")


def without_wall_times(report: dict) -> dict:
    """The report with every wall-clock figure removed (to compare cells computed by different runs)."""
    return {
        k: without_wall_times(v) if isinstance(v, dict) else v
        for k, v in report.items()
        if not (k in _WALL_KEYS or k.endswith("wall_seconds"))
    }


def load_cell(path: Path) -> dict | None:
    """A finished cell report, or None (missing, or unreadable: rerun it rather than trust it)."""
    try:
        rep = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    return rep if isinstance(rep, dict) and "error" in rep and "seed" in rep else None


def _finished(path: Path, scenario: str, spec: dict) -> bool:
    """Whether the cell at `path` holds a result to keep: finished (not lost) — and computed for the scenario
    `scenario` names now. A YAML file edited between two runs of a bench kept its old cells: the table
    showed the old scenario's results under the new one's name. Compared on the keys the cell recorded
    (a later simplan may record more)."""
    rep = load_cell(path)
    if rep is None or rep.get("lost"):
        return False
    old = rep.get("scenario_spec")
    if isinstance(old, dict):
        changed = next((k for k in old if k != "name" and old[k] != spec.get(k)), None)
        if changed is not None:
            raise UserError(
                f"--scenarios {short(scenario)}: its '{changed}' differs from what the cell {short(path.name)} was "
                "computed for (the file changed since?); bench it into another folder, or delete its cells"
            )
    return True


def _save_cell(path: Path, rep: dict) -> None:
    tmp = path.with_name(path.name + ".part")
    tmp.write_text(json.dumps(rep, indent=1, default=json_default))
    os.replace(tmp, path)  # a killed bench never leaves a half-written cell


def run_bench(
    scenarios: list[str],
    variants: list[Variant],
    seeds: list[int],
    out_dir: Path,
    workers: int = 2,
    timeout_s: float = 600.0,
    progress: bool = True,
    executor=None,
) -> list[dict]:
    """Run every missing cell on `executor` (default: a local pool of `workers`), then return all rows
    (finished cells from earlier runs, by any executor, included)."""
    from simplan.loaders import load_scenario

    check_request(scenarios, variants, out_dir, len(seeds))  # bad input fails before any work starts
    loaded = {s: load_scenario(s) for s in scenarios}
    cells_dir = out_dir / "cells"
    paths = {
        (s, v.name, seed): cells_dir / f"{cell_key(s, v, seed)}.json"
        for s in scenarios
        for v in variants
        for seed in seeds
    }
    if len({cell_key("", v, 0) for v in variants}) < len(variants):
        raise UserError("two planner variants give the same cell file name: give them distinct labels")
    owner: dict[Path, str] = {}
    for (s, _, _), path in paths.items():  # 'maps/a.yaml' and 'maps_a.yaml' would share cells: one's results twice
        other = owner.setdefault(path, s)
        if other != s:
            raise UserError(
                f"--scenarios {short(other)} and {short(s)} give the same cell file names; "
                "name one of them differently (another folder or file name)"
            )
    write_spec(scenarios, variants, out_dir)
    cells_dir.mkdir(parents=True, exist_ok=True)
    specs = {s: json.loads(json.dumps(loaded[s].to_dict(), default=json_default)) for s in scenarios}
    todo = [
        (s, v, seed)
        for s in scenarios
        for v in variants
        for seed in seeds
        if not _finished(paths[s, v.name, seed], s, specs[s])
    ]
    if todo:
        bar = ClusterBar(len(todo), "bench cells", "cell", disable=not progress)
        jobs = [(loaded[s], s, v, seed, timeout_s) for s, v, seed in todo]
        with contextlib.ExitStack() as stack:
            if executor is None:
                executor = stack.enter_context(LocalExecutor(workers))
            for i, rep in executor.map_unordered(run_cell, jobs, bar=bar):
                s, v, seed = todo[i]
                if isinstance(rep, Lost):  # failed in this table; a rerun runs a `lost` cell again
                    rep = {"error": rep.reason, "lost": True, "scenario": s, "planner": v.name, "seed": seed}
                _save_cell(paths[s, v.name, seed], rep)
                bar.add(failed=bool(rep["error"]))
            bar.close()
    rows = []
    for s in scenarios:
        for v in variants:
            for seed in seeds:
                rep = load_cell(paths[s, v.name, seed])
                if rep is None:
                    raise UserError(f"cell {paths[s, v.name, seed]} is unreadable: delete it and rerun")
                rows.append(row_from_report(rep))
    return rows
