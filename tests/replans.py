"""Recorded closed-loop replans (tests/data/slowed_*.npz: the loop's own plan, velocities and speed limits
at one replan of a map run with robot 0 weakened), as the plan and time_plan options to time them with."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from simplan.plan import Plan


def load_replan(name: str) -> tuple[Plan, dict]:
    """(plan, options) of tests/data/<name>.npz: options time it per robot from the recorded velocities
    with the recorded speed limits."""
    z = np.load(Path(__file__).parent / "data" / f"{name}.npz")
    plan = Plan(positions=z["positions"], dt=float(z["dt"]))
    return plan, dict(initial_velocity=z["v0"], timing="robots", robot_v_max=z["robot_v_max"])
