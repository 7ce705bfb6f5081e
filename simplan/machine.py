"""One line describing this machine, printed by every benchmark so its figures can be compared."""

from __future__ import annotations

import os
import platform
from pathlib import Path


def cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def machine_line() -> str:
    return f"machine: {cpu_model()}, {os.cpu_count()} cores, python {platform.python_version()}"


def machine_info() -> dict:
    """Where a result was computed (saved with each bench cell: tables may mix machines)."""
    return {"host": platform.node(), "cpu": cpu_model(), "cores": os.cpu_count()}
