"""Fault injection for executor tests: SIGKILL real worker processes mid-run, as an OOM killer would."""

from __future__ import annotations

import os
import signal
import threading
import time
from pathlib import Path


def processes():
    """(pid, parent pid, command line) of every process we can read."""
    for d in Path("/proc").iterdir():
        if not d.name.isdigit():
            continue
        try:
            cmdline = (d / "cmdline").read_bytes()
            ppid = int((d / "stat").read_text().rsplit(")", 1)[1].split()[1])
        except (OSError, ValueError, IndexError):
            continue
        yield int(d.name), ppid, cmdline


def _descends_from_us(pid: int) -> bool:
    """Whether this test process is an ancestor of `pid` (other sessions share the machine: their
    workers are not ours to kill)."""
    me = os.getpid()
    for _ in range(16):
        if pid == me:
            return True
        try:
            pid = int(Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[1])
        except (OSError, ValueError, IndexError):
            return False
        if pid <= 1:
            return False
    return False


def processes_with_env(key: str, value: str) -> list[int]:
    """Pids of the processes (of this user) whose environment has key=value: a child process tree
    tagged at its start, found even after its parent died and it was re-parented."""
    entry = f"{key}={value}".encode()
    found = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                if entry in (d / "environ").read_bytes().split(b"\0"):
                    found.append(int(d.name))
            except OSError:
                continue
    return found


def pool_worker(pid: int, ppid: int, cmdline: bytes) -> bool:
    """A spawned process-pool worker of this test process."""
    return ppid == os.getpid() and b"spawn_main" in cmdline


def ray_task(name: str):
    """A worker of the Ray instance this process started, while it executes task `name` (Ray titles
    it 'ray::NAME'; the instance's raylet is a child of this process)."""
    title = f"ray::{name}".encode()
    return lambda pid, ppid, cmdline: cmdline.split(b"\0")[0] == title and _descends_from_us(pid)


class WorkerKiller(threading.Thread):
    """Kills the first `count` matching processes, each once it has been seen for `after` seconds."""

    def __init__(self, match, count: int = 1, after: float = 0.3, timeout: float = 60.0):
        super().__init__(daemon=True)
        self.match, self.count, self.after, self.timeout = match, count, after, timeout
        self.killed: list[int] = []
        self._stop_event = threading.Event()

    def run(self):
        seen: dict[int, float] = {}
        end = time.monotonic() + self.timeout
        while len(self.killed) < self.count and time.monotonic() < end and not self._stop_event.is_set():
            now = time.monotonic()
            for pid, ppid, cmdline in processes():
                if pid in self.killed or not self.match(pid, ppid, cmdline):
                    continue
                if now - seen.setdefault(pid, now) >= self.after:
                    try:
                        os.kill(pid, signal.SIGKILL)
                    except OSError:
                        continue
                    self.killed.append(pid)
                    break
            time.sleep(0.005)

    def __enter__(self):
        self.start()
        return self

    def __exit__(self, *exc):
        self._stop_event.set()
        self.join()
