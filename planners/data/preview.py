"""A look at a dataset: sample worlds with their trajectories, and histograms of length and curvature.

Worlds are rebuilt from the saved `world_seed` and config, so the picture also checks that a file's
metadata reproduces its worlds.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from planners.data.dataset import load_dataset
from planners.data.worlds import make_world
from simplan.geometry import Box, Circle


def curvature(traj: np.ndarray) -> np.ndarray:
    """Unsigned discrete curvature (1/m) at the interior points of trajectories (..., T, 2)."""
    seg = np.diff(traj, axis=-2)
    heading = np.arctan2(seg[..., 1], seg[..., 0])
    turn = np.abs((np.diff(heading, axis=-1) + np.pi) % (2 * np.pi) - np.pi)
    ds = 0.5 * (np.linalg.norm(seg[..., 1:, :], axis=-1) + np.linalg.norm(seg[..., :-1, :], axis=-1))
    return turn / np.maximum(ds, 1e-9)


def _draw_obstacles(ax, field) -> None:
    from matplotlib.patches import Circle as CirclePatch
    from matplotlib.patches import Rectangle

    for o in field.obstacles:
        if isinstance(o, Circle):
            ax.add_patch(CirclePatch(o.center, o.radius, color="0.35"))
        elif isinstance(o, Box):
            w, h = o.size
            c, s = np.cos(o.yaw), np.sin(o.yaw)
            corner = np.array(o.center) - np.array([c * w - s * h, s * w + c * h]) / 2
            ax.add_patch(Rectangle(tuple(corner), w, h, angle=np.degrees(o.yaw), color="0.35"))


def draw_preview(data_path: str | Path, png: str | Path, n_worlds: int = 9, seed: int = 0) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    arrays, cfg = load_dataset(data_path)
    traj_world = arrays["trajectories"].astype(float) * cfg.scale + arrays["start"][:, None]
    seeds = arrays["world_seed"]
    unique = np.unique(seeds)
    pick = np.random.default_rng(seed).choice(unique, size=min(n_worlds, len(unique)), replace=False)
    cols = 3
    rows = -(-len(pick) // cols) + 1
    fig = plt.figure(figsize=(4 * cols, 4 * rows))
    for k, ws in enumerate(pick):
        ax = fig.add_subplot(rows, cols, k + 1)
        world = make_world(cfg.world, int(ws))
        _draw_obstacles(ax, world.field)
        for t in traj_world[seeds == ws]:
            ax.plot(t[:, 0], t[:, 1], "-", lw=1.2)
            ax.plot(*t[0], "go", ms=4)
            ax.plot(*t[-1], "r*", ms=6)
        ax.set_xlim(-cfg.world.pad, world.size + cfg.world.pad)
        ax.set_ylim(-cfg.world.pad, world.size + cfg.world.pad)
        ax.set_aspect("equal")
        ax.set_title(f"world {ws % 10**6} · {len(world.field)} obstacles", fontsize=9)
        ax.tick_params(labelsize=7)
    straight = np.linalg.norm(arrays["goal"] - arrays["start"], axis=1)
    ax = fig.add_subplot(rows, 3, 3 * rows - 2)
    bins = np.linspace(0, max(arrays["length"].max(), straight.max()) + 0.5, 40)
    ax.hist(arrays["length"], bins=bins, alpha=0.7, label="path length")
    ax.hist(straight, bins=bins, alpha=0.7, label="start–goal distance")
    ax.set_xlabel("m")
    ax.legend(fontsize=8)
    ax.set_title(f"{len(straight)} trajectories", fontsize=9)
    ax = fig.add_subplot(rows, 3, 3 * rows - 1)
    kappa = curvature(traj_world)
    ax.hist(np.clip(kappa.ravel(), 0, 5), bins=50, log=True)
    ax.set_xlabel("curvature at waypoints (1/m, clipped at 5)")
    ax = fig.add_subplot(rows, 3, 3 * rows)
    ax.hist(np.clip(arrays["length"] / np.maximum(straight, 1e-9), 1, 2.5), bins=40, log=True)
    ax.set_xlabel("path length / start–goal distance (clipped at 2.5)")
    fig.tight_layout()
    png = Path(png)
    fig.savefig(png, dpi=80)
    plt.close(fig)
    return png
