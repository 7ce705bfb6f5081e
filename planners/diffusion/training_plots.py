"""The two pictures a training run writes beside its weights: the loss curve and a sample preview.

matplotlib's object API only (no pyplot: no global backend state), imported when a run finishes.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np


def plot_loss(losses: list[float], path: Path) -> None:
    from matplotlib.figure import Figure  # no pyplot: no global backend state

    y = np.asarray(losses, dtype=np.float64)
    fig = Figure(figsize=(6, 4))
    ax = fig.add_subplot()
    x = np.arange(1, len(y) + 1)
    ax.plot(x, y, color="tab:blue", alpha=0.25, lw=0.5, label="per step")
    w = max(1, len(y) // 100)
    if len(y) >= w > 1:
        sm = np.convolve(y, np.ones(w) / w, mode="valid")
        ax.plot(x[w - 1 :], sm, color="tab:blue", lw=1.5, label=f"mean of {w}")
    ax.set_yscale("log")
    ax.set_xlabel("step")
    ax.set_ylabel("ε-MSE")
    ax.grid(alpha=0.3, which="both")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def plot_samples(traj_m: np.ndarray, path: Path, title: str) -> None:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6, 6))
    ax = fig.add_subplot()
    for tr in traj_m:
        ax.plot(tr[:, 0], tr[:, 1], lw=0.8, alpha=0.8)
        ax.plot(tr[-1, 0], tr[-1, 1], ".", ms=3, color="k")
    ax.plot(0, 0, "o", color="tab:red", ms=6)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(title, fontsize=9)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
