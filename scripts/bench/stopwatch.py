"""Wall and CPU seconds of a call, for this folder's benchmarks (CPU time stays honest on a shared machine)."""

from __future__ import annotations

import statistics
import time


def measure(fn):
    """(result, wall seconds, CPU seconds) of one call of fn()."""
    w, c = time.perf_counter(), time.process_time()
    out = fn()
    return out, time.perf_counter() - w, time.process_time() - c


def timed(fn, repeats: int):
    """(last result, median wall seconds, median CPU seconds) of fn() over `repeats` calls."""
    runs = [measure(fn) for _ in range(repeats)]
    return runs[-1][0], statistics.median(r[1] for r in runs), statistics.median(r[2] for r in runs)
