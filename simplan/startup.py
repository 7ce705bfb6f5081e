"""What a process does first (the CLI's main, every script, a bench or dataset worker): the one thread
policy, and the GL backend when it will render. Nothing here runs at import.

Thread pools spin-wait when the cores are shared (measured: OpenBLAS 250x, torch 20x slower under load),
so one thread per pool is the default; a user's OMP_NUM_THREADS / OPENBLAS_NUM_THREADS / MKL_NUM_THREADS
wins. The variables reach libraries loaded later and child processes; threadpoolctl limits the pools
already loaded (numpy's OpenBLAS, torch's OpenMP), so the order of imports does not matter.
"""

from __future__ import annotations

import os
import sys

_VARS = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


def thread_env(threads: int) -> dict[str, str]:
    """The environment that gives a child process `threads` threads per pool (read when numpy loads)."""
    return dict.fromkeys(_VARS, str(int(threads)))


def _from_env() -> int | None:
    for var in _VARS:
        try:
            n = int(os.environ.get(var, ""))
        except ValueError:
            continue
        if n > 0:
            return n
    return None


def apply_thread_policy(threads: int | None = None) -> int:
    """Set every thread pool of this process (and its future children) to `threads`; None: the user's
    environment if it names a count, else 1. Returns the count applied."""
    from threadpoolctl import threadpool_limits

    if threads is None:
        threads = _from_env() or 1
        for var in _VARS:
            os.environ.setdefault(var, str(threads))
    else:
        threads = int(threads)
        os.environ.update(thread_env(threads))
    threadpool_limits(threads)
    if "torch" in sys.modules:  # torch reads OMP_NUM_THREADS when it loads; once loaded, tell it
        sys.modules["torch"].set_num_threads(threads)
    return threads


def start(render: bool = False) -> None:
    """Start-up of the CLI and the scripts: the thread policy; with `render`, the GL backend (it must be
    chosen before anything imports mujoco)."""
    apply_thread_policy()
    if render:
        from simplan.render import select_gl_backend

        select_gl_backend()
