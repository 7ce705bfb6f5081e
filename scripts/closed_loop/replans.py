"""A closed loop's replans of robots of different limits, recorded and timed again, this checkout against a
baseline commit on the very same inputs (docs/closed_loop_maps.md, twentieth session).

    python scripts/closed_loop/replans.py record --maps b-bottleneck-1.2-6 --seed 0 --out runs/replans
    python scripts/closed_loop/replans.py time runs/replans/b-bottleneck-1.2-6-s0 [--baseline a44d0b6]

`record` runs maps_bench.py's slowed run (robot 0 at 0.3 m/s from t = 0.5 s) of each map and writes every
`time_plan` call the loop makes on robots of different limits as <out>/<map>-s<seed>/<k>.npz (the plan, dt,
velocities, speed limits, control step and the scenario's limits): closed-loop runs diverge as soon as one
replan differs, so timings are compared here replan by replan instead. `time` times each recorded replan with
both versions (the baseline's `simplan/` from `git archive`, in its own process) and prints, per folder, the
sum of the robots' finish times over all replans, how many replans each version finishes sooner in all, CPU
seconds (time.process_time), how many replans give the very same samples, and whether every result
is proven.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.append(str(ROOT))  # (run as a script: scripts.* from the checkout, after PYTHONPATH)
from scripts.bench.baseline import baseline_source, run_worker, samples_sha1  # noqa: E402


def record(maps: list[str], seed: int, out: Path) -> None:
    import numpy as np

    import simplan.loop as loop
    from scripts.closed_loop import maps_bench

    timed = loop.time_plan
    folder, count = None, 0

    def recorded(plan, limits, control_dt=0.01, initial_velocity=None, timing="team", robot_v_max=None, **kw):
        nonlocal count
        if robot_v_max is not None and np.ptp(robot_v_max) > 0 and plan.n_robots > 1:
            count += 1
            np.savez_compressed(folder / f"{count:03d}.npz", positions=plan.positions, dt=plan.dt,
                                v0=np.zeros((plan.n_robots, 2)) if initial_velocity is None else initial_velocity,
                                robot_v_max=robot_v_max, control_dt=control_dt, v_max=limits.v_max,
                                a_max=limits.a_max, j_max=limits.j_max)  # fmt: skip
        return timed(plan, limits, control_dt, initial_velocity=initial_velocity, timing=timing,
                     robot_v_max=robot_v_max, **kw)  # fmt: skip

    loop.time_plan = recorded  # (the loop's own calls: simplan.loop imported time_plan by name)
    for name in maps:
        folder, count = out / f"{name}-s{seed}", 0
        folder.mkdir(parents=True, exist_ok=True)
        maps_bench.main(["--maps", name, "--kinds", "slow", "--seed", str(seed)])
        print(f"{folder}: {count} replans recorded", flush=True)


def worker(folder: str) -> list[dict]:
    """Time every recorded replan of `folder` with the simplan on the path."""
    import numpy as np

    from simplan.plan import Plan
    from simplan.scenario import Limits
    from simplan.timing import phase, time_plan

    rows = []
    for f in sorted(Path(folder).glob("*.npz")):
        z = np.load(f)
        plan = Plan(positions=z["positions"], dt=float(z["dt"]))
        limits = Limits(v_max=float(z["v_max"]), a_max=float(z["a_max"]), j_max=float(z["j_max"]))
        phase.clear_piece_cache()
        c = time.process_time()
        ref = time_plan(plan, limits, float(z["control_dt"]), initial_velocity=z["v0"], timing="robots",
                        robot_v_max=z["robot_v_max"])  # fmt: skip
        cpu = time.process_time() - c
        rows.append({"replan": f.name, "used": ref.method, "finish_sum_s": float(ref.finish_times().sum()),
                     "proof_ok": bool(ref.info["proof"]["ok"]), "cpu_s": cpu, "samples_sha1": samples_sha1(ref)})  # fmt: skip
    return rows


def compare(folders: list[Path], baseline: str) -> None:
    print(f"| replans | count | finish sum {baseline} → now (s) | sooner now / later now | same samples "
          f"| CPU {baseline} → now (s) | all proven now |")  # fmt: skip
    print("|---|---|---|---|---|---|---|")
    with baseline_source(baseline) as src:
        for folder in folders:
            base, new = (run_worker(v, [__file__, "worker", str(folder)]) for v in (src, ROOT))
            sooner = sum(n["finish_sum_s"] < b["finish_sum_s"] - 1e-6 for b, n in zip(base, new))
            later = sum(n["finish_sum_s"] > b["finish_sum_s"] + 1e-6 for b, n in zip(base, new))
            sums = [sum(r["finish_sum_s"] for r in rows) for rows in (base, new)]
            cpu = [sum(r["cpu_s"] for r in rows) for rows in (base, new)]
            proven = all(r["proof_ok"] for r in new)
            same = sum(b["samples_sha1"] == n["samples_sha1"] for b, n in zip(base, new))
            print(f"| {folder.name} | {len(new)} | {sums[0]:.0f} → {sums[1]:.0f} | {sooner} / {later} | {same} | "
                  f"{cpu[0]:.1f} → {cpu[1]:.1f} | {'yes' if proven else 'NO'} |", flush=True)  # fmt: skip


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="command", required=True)
    rec = sub.add_parser("record", help="run the slowed closed loop on maps, recording its mixed-limit replans")
    rec.add_argument("--maps", required=True, help="map files of scripts/maps/scenarios (commas)")
    rec.add_argument("--seed", type=int, default=0)
    rec.add_argument("--out", default="runs/replans")
    tim = sub.add_parser("time", help="time recorded replans with this checkout and a baseline commit")
    tim.add_argument("folders", nargs="+")
    tim.add_argument("--baseline", default="main")
    work = sub.add_parser("worker")
    work.add_argument("folder")
    args = ap.parse_args(argv)
    if args.command == "record":
        record(args.maps.split(","), args.seed, Path(args.out))
    elif args.command == "time":
        missing = [f for f in args.folders if not Path(f).is_dir()]
        if missing:
            print(f"replans: not a folder: {missing[0]}", file=sys.stderr)
            return 2
        compare([Path(f) for f in args.folders], args.baseline)
    else:
        import simplan

        print(json.dumps({"src": simplan.__file__, "rows": worker(args.folder)}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
