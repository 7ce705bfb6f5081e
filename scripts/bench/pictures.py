"""Pictures without GL, timed: the run figure of a 32-robot run (target ≤ 2 s) and the matplotlib
animation of swap-8 (target ≥ 10 frames per second of rendering).

    python scripts/bench/pictures.py [--repeats 5] [--out docs/pictures.md]

Wall and CPU seconds are both reported: on a shared machine the wall time includes waiting for a core,
the process CPU time does not. The executions come from `simplan.run` (orca-bias: plans swap-32 in well
under a second; the figure's cost does not depend on the planner).
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
from pathlib import Path

from stopwatch import measure  # this folder's helper

import simplan
from simplan.machine import machine_line
from simplan.startup import start


def bench_figure(run, repeats: int, folder: Path) -> dict:
    """run.figure() + PNG write, as `Run.plot` does; the first call includes matplotlib's import."""
    times = [measure(lambda k=k: run.plot(folder / f"fig{k}.png"))[1:] for k in range(repeats + 1)]
    steady = times[1:]
    return {
        "first_wall": times[0][0],
        "wall": statistics.median(t[0] for t in steady),
        "cpu": statistics.median(t[1] for t in steady),
        "samples": len(run.execution.times),
    }


def bench_animation(run, fps: float, folder: Path) -> dict:
    from simplan.animation import MatplotlibAnimator, frame_times

    animator = MatplotlibAnimator(run.scenario, run.execution, plan=run.plan)
    ts = frame_times(run.execution.sim_seconds, fps)
    _, wall, cpu = measure(lambda: [animator.frame(float(t)) for t in ts])
    out = {"frames": len(ts), "render_fps_wall": len(ts) / wall, "render_fps_cpu": len(ts) / cpu}
    for suffix in ("mp4", "gif"):
        _, w, c = measure(lambda s=suffix: run.animate(folder / f"anim.{s}", fps=fps))
        out[f"{suffix}_fps_wall"], out[f"{suffix}_fps_cpu"] = len(ts) / w, len(ts) / c
        out[f"{suffix}_bytes"] = (folder / f"anim.{suffix}").stat().st_size
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--fps", type=float, default=20.0)
    ap.add_argument("--out", default=None, help="also write the markdown table here")
    args = ap.parse_args(argv)
    start()
    folder = Path(tempfile.mkdtemp(prefix="bench-pictures-"))
    big = simplan.run("swap-32", planner="orca-bias", progress=False)
    s8 = simplan.run("swap-8", planner="orca-bias", progress=False)
    fig = bench_figure(big, args.repeats, folder)
    anim = bench_animation(s8, args.fps, folder)
    lines = [
        f"{machine_line()}; load average {os.getloadavg()[0]:.1f} when it ran",
        "",
        "| measurement | wall | CPU | target |",
        "|---|---|---|---|",
        f"| run figure, swap-32 ({fig['samples']} samples × 32 robots), median of {args.repeats} "
        f"| {fig['wall']:.2f} s (first call {fig['first_wall']:.2f} s) | {fig['cpu']:.2f} s | ≤ 2 s |",
        f"| animation swap-8, rendering ({anim['frames']} frames) | {anim['render_fps_wall']:.0f} fps "
        f"| {anim['render_fps_cpu']:.0f} fps | ≥ 10 fps |",
        f"| animation swap-8 → mp4 (H.264, {anim['mp4_bytes'] / 1e3:.0f} kB) | {anim['mp4_fps_wall']:.0f} fps "
        f"| {anim['mp4_fps_cpu']:.0f} fps | |",
        f"| animation swap-8 → gif ({anim['gif_bytes'] / 1e3:.0f} kB) | {anim['gif_fps_wall']:.0f} fps "
        f"| {anim['gif_fps_cpu']:.0f} fps | |",
    ]
    text = "\n".join(lines) + "\n"
    print(text)
    if args.out:
        Path(args.out).write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
