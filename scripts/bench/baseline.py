"""A baseline commit's `simplan/` beside this checkout's, for benchmarks that time both side by side
(scripts/bench/timing_speed.py, scripts/closed_loop/replans.py): the baseline's package extracted with
`git archive` into a temporary folder, and a worker process run with it first on PYTHONPATH."""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import subprocess
import sys
import tempfile
from collections.abc import Iterator
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


@contextlib.contextmanager
def baseline_source(commit: str) -> Iterator[Path]:
    """A temporary folder holding `commit`'s simplan/ (removed on exit)."""
    with tempfile.TemporaryDirectory() as tmp:
        archive = subprocess.run(["git", "archive", commit, "simplan"], cwd=ROOT, capture_output=True, check=True)
        subprocess.run(["tar", "-x", "-C", tmp], input=archive.stdout, check=True)
        yield Path(tmp)


def run_worker(src: Path, argv: list[str]) -> list:
    """Run `python argv...` with src's simplan (src: ROOT for this checkout, or a baseline_source folder);
    the worker prints {"src": simplan.__file__, "rows": [...]} as its last line, and src is checked against
    the simplan it really imported. Returns the rows."""
    env = dict(os.environ, PYTHONPATH=f"{src}{os.pathsep}{ROOT}")
    out = subprocess.run([sys.executable, *argv], env=env, capture_output=True, text=True, check=True, cwd=ROOT)
    got = json.loads(out.stdout.strip().splitlines()[-1])
    assert got["src"].startswith(str(src)), f"{got['src']} is not the version under test ({src})"
    return got["rows"]


def samples_sha1(ref) -> str:
    """One digest of a Reference's samples (t, positions, velocities, accelerations): equal only where
    two timings gave the very same floats."""
    import numpy as np

    arrays = (ref.t, ref.positions, ref.velocities, ref.accelerations)
    return hashlib.sha1(b"".join(np.ascontiguousarray(x).tobytes() for x in arrays)).hexdigest()
