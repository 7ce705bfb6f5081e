"""Ctrl-C on `simplan bench --executor ray`, N times: how often the CLI exits 130 with "simplan: interrupted".

    python scripts/bench/ray_interrupts.py --runs 16

Each run starts the CLI as a process of its own (its own local Ray instance) on a 6-cell grid, sends it
SIGINT as soon as the first cell is on disk, and records the exit code; a run that ends otherwise keeps
its stderr (the Ray crash, if any) in the output folder. Needs the ray extra. docs/ray.md quotes it.
"""

from __future__ import annotations

import argparse
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def one_run(out: Path) -> tuple[int, bool]:
    argv = ["bench", "--scenarios", "swap-2,swap-3", "--planners", "orca-bias:bias=0.2|0.4;straight",
            "--seeds", "0", "--out", str(out), "--executor", "ray", "--workers", "2"]  # fmt: skip
    cli = subprocess.Popen([sys.executable, "-m", "simplan.cli", *argv], stdout=subprocess.DEVNULL,
                           stderr=subprocess.PIPE)  # fmt: skip
    deadline = time.monotonic() + 120
    while not list((out / "cells").glob("*.json")) and cli.poll() is None and time.monotonic() < deadline:
        time.sleep(0.01)
    cli.send_signal(signal.SIGINT)
    _, err = cli.communicate(timeout=120)
    ok = cli.returncode == 130 and b"simplan: interrupted" in err
    if not ok:
        (out / "stderr.txt").write_bytes(err)
    return cli.returncode, ok


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=16)
    args = ap.parse_args()
    root = Path(tempfile.mkdtemp(prefix="ray-interrupts-"))
    bad = 0
    for k in range(args.runs):
        out = root / f"run{k}"
        code, ok = one_run(out)
        bad += not ok
        print(f"run {k}: exit {code}" + ("" if ok else f"  (stderr kept: {out / 'stderr.txt'})"), flush=True)
    print(f"{args.runs - bad} of {args.runs} runs exited 130 with 'simplan: interrupted'")


if __name__ == "__main__":
    main()
