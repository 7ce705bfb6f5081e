"""Where bench cells and dataset chunks run: a local process pool (the default) or a Ray cluster.

Both executors map a module-level function over argument tuples and hand each result back to the driver
as it finishes, in any order. Workers only compute; the driver alone writes files (atomically), so a
result is the same bytes whichever executor or machine computed it, and runs of either kind resume each
other. A job whose worker process dies (killed, out of memory, node lost) runs again, at most
`max_attempts` times in all; after that it comes back as `Lost` for the caller to record.

    with make_executor("ray", workers=None, address="auto") as ex:
        for index, value in ex.map_unordered(fn, [(a, b), ...], bar=bar):
            ...

Ray is an optional extra (`pip install 'simplan[ray]'`) and is imported only by RayExecutor.
"""

from __future__ import annotations

import contextlib
import os
import signal
import time
from collections import deque
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass

from simplan.errors import UserError
from simplan.limits import short
from simplan.startup import thread_env

EXECUTORS = ("local", "ray")
MAX_ATTEMPTS = 3
# One thread per worker process (the project's policy: thread pools spin-wait on shared cores, and a
# fixed thread count keeps BLAS reductions, hence results, the same on every machine). Set in each
# worker's environment before numpy loads there.
ONE_THREAD_ENV = thread_env(1)


@dataclass(frozen=True)
class Lost:
    """A job whose worker died on every attempt; `reason` says how."""

    reason: str


class ClusterBar:
    """One tqdm bar over all workers: done (the bar), failed and running (its postfix)."""

    def __init__(self, total: int, desc: str, unit: str, disable: bool = False, initial: int = 0):
        from tqdm.auto import tqdm

        self.bar = tqdm(total=total, initial=initial, desc=desc, unit=unit, disable=disable, smoothing=0.1)
        self.failed = self.running = 0
        self.extra: dict = {}

    def set_running(self, n: int) -> None:
        if n != self.running:
            self.running = n
            self._postfix()

    def add(self, amount: int = 1, failed: bool = False, **extra) -> None:
        self.failed += bool(failed)
        self.extra.update(extra)
        self.bar.update(amount)
        self._postfix()

    def _postfix(self) -> None:
        self.bar.set_postfix(failed=self.failed, running=self.running, **self.extra)

    def close(self) -> None:
        self.bar.close()


def _ignore_sigint() -> None:
    """Pool workers leave Ctrl-C to the driver, which stops them (no half-finished job is reported)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


@contextlib.contextmanager
def _environ(env: dict[str, str]):
    """os.environ with `env` set while the pool spawns its workers (they copy it), restored after."""
    saved = {k: os.environ.get(k) for k in env}
    os.environ.update(env)
    try:
        yield
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


class LocalExecutor:
    """A pool of `workers` spawned processes on this machine, kept until close() (workers keep their
    imports and caches between map calls); a dead worker breaks the pool, so the pool is rebuilt and the
    jobs that were in flight on it run again (at most `max_attempts` each)."""

    name = "local"

    def __init__(self, workers: int = 2, max_attempts: int = MAX_ATTEMPTS, env: dict | None = None):
        if workers < 1:
            raise UserError(f"--workers must be ≥ 1, got {workers}")
        self.workers = workers
        self.max_attempts = max_attempts
        self.env = ONE_THREAD_ENV if env is None else env
        self._pool = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True)
            self._pool = None

    def map_unordered(
        self, fn: Callable, jobs: Sequence[tuple], bar: ClusterBar | None = None
    ) -> Iterator[tuple[int, object]]:
        import multiprocessing as mp
        from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
        from concurrent.futures.process import BrokenProcessPool

        queue = deque(range(len(jobs)))
        attempts = [0] * len(jobs)
        pending: dict = {}
        try:
            with _environ(self.env):  # workers are spawned on demand, inside submit()
                while queue or pending:
                    if self._pool is None:
                        self._pool = ProcessPoolExecutor(
                            self.workers, mp.get_context("spawn"), _ignore_sigint
                        )
                    while queue and len(pending) < self.workers:  # in flight = running: no backlog
                        i = queue.popleft()
                        attempts[i] += 1
                        pending[self._pool.submit(fn, *jobs[i])] = i
                    if bar:
                        bar.set_running(len(pending))
                    done, _ = wait(pending, return_when=FIRST_COMPLETED)
                    broken = []
                    for fut in done:
                        i = pending.pop(fut)
                        try:
                            value = fut.result()
                        except BrokenProcessPool:
                            broken.append(i)
                            continue
                        yield i, value
                    if broken:  # every job still in flight on the broken pool is lost with it
                        for fut, i in pending.items():
                            if fut.done() and fut.exception() is None:
                                yield i, fut.result()
                            else:
                                broken.append(i)
                        pending.clear()
                        _stop(self._pool)
                        self._pool = None
                        for i in sorted(broken, reverse=True):
                            if attempts[i] < self.max_attempts:
                                queue.appendleft(i)  # first in line again
                            else:
                                yield i, Lost(f"worker process died, {attempts[i]} attempt(s)")
        finally:
            if pending and self._pool is not None:  # Ctrl-C, an error, or the caller stopped early
                _stop(self._pool)
                self._pool = None
            if bar:
                bar.set_running(0)


def _stop(pool) -> None:
    """Shut a pool down now: queued jobs cancelled, running workers terminated (they ignore SIGINT).
    ProcessPoolExecutor has no public way to stop a running worker before Python 3.14."""
    for proc in list(getattr(pool, "_processes", {}).values()):
        with contextlib.suppress(Exception):
            proc.terminate()
    pool.shutdown(wait=True, cancel_futures=True)


class RayExecutor:
    """Jobs as Ray tasks (one CPU each) on a cluster (`address`, e.g. "auto" or "ray://host:10001") or
    on a local instance of `workers` CPUs started for this run (and stopped after it). Ray reruns a task
    whose worker or node died, elsewhere if need be, up to `max_attempts` runs in all."""

    name = "ray"

    def __init__(
        self,
        address: str | None = None,
        workers: int | None = None,
        max_attempts: int = MAX_ATTEMPTS,
        env: dict | None = None,
    ):
        try:
            import ray
        except ImportError:
            raise UserError("--executor ray needs Ray: pip install 'simplan[ray]'") from None
        if workers is not None and workers < 1:
            raise UserError(f"--workers must be ≥ 1, got {workers}")
        self.ray = ray
        self.max_attempts = max_attempts
        self.env = ONE_THREAD_ENV if env is None else env
        self.started = not ray.is_initialized()  # an instance we start is ours to stop
        where = "--address"
        if address is None and os.environ.get("RAY_ADDRESS", "").strip():  # ray.init would join it anyway,
            # and its errors named '--address None' (or "num_cpus must not be provided")
            address, where = os.environ["RAY_ADDRESS"].strip(), "RAY_ADDRESS"
        if self.started and address not in (None, "auto"):
            _check_reachable(address, where)  # ray.init would retry an address nobody listens on for minutes
        if self.started:
            kwargs = dict(address=address, include_dashboard=False, logging_level="warning")
            if address is None:  # a small local instance: this machine is shared
                kwargs.update(num_cpus=workers or 2, object_store_memory=100 * 2**20)
            try:
                with _environ(self.env) if address is None else contextlib.nullcontext():
                    ray.init(**kwargs)  # a local instance's workers inherit the environment
            except (ConnectionError, ValueError, RuntimeError) as e:
                first = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
                raise UserError(f"{where} {short(address)}: cannot reach a Ray cluster ({first[:200]})") from None
        self.fixed_workers = workers
        self.local = self.started and address is None  # started here with self.env: prestarted workers

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def close(self) -> None:
        if self.started and self.ray.is_initialized():
            self.ray.shutdown()
            self.started = False

    def capacity(self) -> int:
        """Tasks kept in flight: the given worker count, else every CPU the cluster has now."""
        if self.fixed_workers:
            return self.fixed_workers
        return max(1, int(self.ray.cluster_resources().get("CPU", 1)))

    def map_unordered(
        self, fn: Callable, jobs: Sequence[tuple], bar: ClusterBar | None = None
    ) -> Iterator[tuple[int, object]]:
        ray = self.ray
        # Retried on worker or node death only. A cluster's workers get the environment with the task
        # (Ray starts and keeps workers per environment); a local instance's have it already.
        options = dict(num_cpus=1, max_retries=self.max_attempts - 1, retry_exceptions=False)
        if not self.local:
            options["runtime_env"] = {"env_vars": dict(self.env)}
        task = ray.remote(fn).options(**options)
        queue = deque(range(len(jobs)))
        pending: dict = {}
        capacity, checked = self.capacity(), time.monotonic()
        try:
            while queue or pending:
                if time.monotonic() - checked > 5.0:  # nodes come and go
                    capacity, checked = self.capacity(), time.monotonic()
                while queue and len(pending) < capacity:
                    i = queue.popleft()
                    pending[task.remote(*jobs[i])] = i
                if bar:
                    bar.set_running(len(pending))
                ready, _ = ray.wait(list(pending), num_returns=1)
                for ref in ready:
                    i = pending.pop(ref)
                    try:
                        value = ray.get(ref)
                    except ray.exceptions.RayTaskError as e:  # the job itself raised: as the pool does
                        raise e.cause if isinstance(e.cause, BaseException) else e from None
                    except ray.exceptions.RayError as e:  # retries used up: worker/node died, OOM
                        value = Lost(f"{type(e).__name__} after {self.max_attempts} attempts")
                    yield i, value
        finally:
            # Ctrl-C or an error: nothing may be left running for a dead driver. Where this executor
            # started the instance or the connection, close() (ray.shutdown) ends the job and Ray kills
            # its workers: no ray.cancel, because any cancel, forced or not, races with a finishing
            # task's reply in Ray's core worker, which then dies on a failed check ("Tried to complete
            # task that was not pending", exit 1 instead of 130: 3 of 12 Ctrl-C runs with non-forced
            # cancels, ray 2.61; ray-project/ray#54798 fixed one path of it). On an instance someone
            # else started (a notebook, tests) the job goes on after us, so there the tasks are
            # cancelled without force and their replies awaited briefly.
            if pending and not self.started:
                for ref in pending:
                    with contextlib.suppress(Exception):
                        ray.cancel(ref)
                with contextlib.suppress(Exception):
                    ray.wait(list(pending), num_returns=len(pending), timeout=10.0)
            if bar:
                bar.set_running(0)


def _check_reachable(address: str, where: str = "--address", timeout_s: float = 5.0) -> None:
    """HOST:PORT or ray://HOST:PORT answers a TCP connection, else a one-line UserError."""
    import socket
    from urllib.parse import urlsplit

    try:  # urlsplit itself raises for 'ray://[::1' ("Invalid IPv6 URL"), .port for a port over 65535
        parts = urlsplit(address if "://" in address else f"ray://{address}")
        host, port = parts.hostname, parts.port
    except ValueError:
        host = port = None
    if not host or port is None:
        raise UserError(f"{where} {short(address)}: expected HOST:PORT, ray://HOST:PORT or auto")
    try:
        socket.create_connection((host, port), timeout=timeout_s).close()
    except OSError as e:
        raise UserError(f"{where} {short(address)}: no Ray cluster answers there ({e.strerror or e})") from None


def make_executor(kind: str = "local", workers: int | None = None, address: str | None = None):
    """The executor for `--executor KIND [--workers N] [--address ADDR]`."""
    if kind == "local":
        if address is not None:
            raise UserError("--address needs --executor ray")
        return LocalExecutor(2 if workers is None else workers)
    if kind == "ray":
        return RayExecutor(address=address, workers=workers)
    raise UserError(f"--executor {short(kind)}: choose one of {', '.join(EXECUTORS)}")


def add_executor_args(parser, workers_help: str = "parallel workers (default 2)") -> None:
    from simplan.option_types import option_int

    parser.add_argument(
        "--executor",
        choices=EXECUTORS,
        default="local",
        help="local: a process pool here (default); ray: Ray tasks (needs simplan[ray])",
    )
    parser.add_argument(
        "--address",
        default=None,
        help="ray: the cluster to join ('auto' = the one `ray start` made here); default: a local instance",
    )
    parser.add_argument(
        "--workers",
        type=option_int(1, 1024),
        default=None,
        help=workers_help + "; with --executor ray --address: every CPU of the cluster",
    )


def executor_from_args(args):
    return make_executor(args.executor, args.workers, args.address)
