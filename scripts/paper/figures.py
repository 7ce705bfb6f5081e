"""Reproduce the paper's figures with the shipped weights: PNGs + a diversity table into docs/figures/.

    python scripts/paper/figures.py [--weights PATH] [--preset default] [--out docs/figures]

Fig. 2  64 single-agent samples of one task (multimodal-1) under Prefix-Ratio and Uniform-Sparse priors
        at several strengths, with a diversity number each (mean pairwise distance between samples, m).
Fig. 3  swaps of 4, 6, 8, 8 (another seed) and 10 robots.
Fig. 4  obstacle swaps of 4 and 6 robots.
Fig. 5/6 the denoising process: x̂0 at chosen steps (500 DDIM steps, paper preset) without and with a
        prior, free space and among obstacles.
"""

from __future__ import annotations

import argparse
import json
from dataclasses import replace
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from planners.diffusion.planner import DiffusionPlanner  # noqa: E402
from simplan.geometry import Box, Circle  # noqa: E402
from simplan.scenario import builtin  # noqa: E402
from simplan.startup import start


def draw_scene(ax, scenario, lim=None):
    for o in scenario.obstacles:
        if isinstance(o, Circle):
            ax.add_patch(plt.Circle(o.center, o.radius, color="0.35"))
        elif isinstance(o, Box):
            c, s = np.cos(o.yaw), np.sin(o.yaw)
            hx, hy = o.size[0] / 2, o.size[1] / 2
            pts = np.array([[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]]) @ np.array([[c, s], [-s, c]])
            ax.add_patch(plt.Polygon(pts + o.center, color="0.35"))
    ax.set_aspect("equal")
    lo, hi = scenario.bounds(margin=2.0)
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_xticks([])
    ax.set_yticks([])


def draw_paths(ax, positions, scenario=None, fade=True):
    cmap = plt.get_cmap("tab10")
    for i, p in enumerate(positions):
        col = cmap(i % 10)
        ax.plot(p[:, 0], p[:, 1], "-", color=col, lw=1.2, alpha=0.9)
        if fade:
            ax.scatter(p[::6, 0], p[::6, 1], s=np.linspace(4, 30, len(p[::6])), color=col, alpha=0.6)
    if scenario is not None:
        ax.scatter(scenario.starts[:, 0], scenario.starts[:, 1], c="red", s=25, zorder=5)
        ax.scatter(scenario.goals[:, 0], scenario.goals[:, 1], c="green", marker="*", s=60, zorder=5)


def diversity(samples: np.ndarray) -> float:
    """Mean pairwise distance between samples, averaged over waypoints (metres)."""
    m = len(samples)
    d = np.linalg.norm(samples[:, None] - samples[None], axis=-1).mean(-1)
    return float(d[np.triu_indices(m, 1)].mean())


def fig2(args, out: Path) -> list[dict]:
    s = builtin("multimodal-1")
    priors = ["none", "prefix-ratio:0.25", "prefix-ratio:0.5", "uniform-sparse:6", "uniform-sparse:15"]
    fig, axs = plt.subplots(1, len(priors), figsize=(4 * len(priors), 4))
    rows = []
    for ax, prior in zip(axs, priors):
        planner = DiffusionPlanner(weights=args.weights, preset=args.preset, prior=prior)
        # The model's own modes: every sample from pure noise, no refine (which would straighten each
        # sample toward its nearest local optimum and hide the spread the prior leaves).
        planner.config = replace(planner.config, start_level=None, refine_iters=0)
        res, _ = planner.sample_single_agent(s, samples=64, seed=0)
        div = diversity(res.positions)
        clear = s.obstacle_field.sdf(res.positions.reshape(-1, 2)).reshape(64, -1).min(1)
        rows.append(
            {"prior": prior, "diversity_m": div, "collision_free": int((clear > s.robot_radius).sum())}
        )
        draw_scene(ax, s)
        draw_paths(ax, res.positions, s, fade=False)
        ax.set_title(f"{prior}\ndiversity {div:.2f} m, {rows[-1]['collision_free']}/64 free")
    fig.tight_layout()
    fig.savefig(out / "fig2_single_agent_priors.png", dpi=80)
    plt.close(fig)
    return rows


def fig_swaps(args, out: Path, names_seeds, fname):
    fig, axs = plt.subplots(1, len(names_seeds), figsize=(4 * len(names_seeds), 4))
    for ax, (name, seed) in zip(axs, names_seeds):
        s = builtin(name)
        plan = DiffusionPlanner(weights=args.weights, preset=args.preset).plan(s, seed=seed)
        draw_scene(ax, s)
        draw_paths(ax, plan.positions, s)
        ax.set_title(f"{name}, seed {seed} ({plan.info['prior']['spec']})")
    fig.tight_layout()
    fig.savefig(out / fname, dpi=80)
    plt.close(fig)


def fig_denoising(args, out: Path, name, prior, fname, steps=500, show=(0, 100, 200, 300, 400, 499)):
    s = builtin(name)
    planner = DiffusionPlanner(
        weights=args.weights, preset="paper", steps=steps, prior=prior, record_steps=show
    )
    plan = planner.plan(s, seed=0)
    fig, axs = plt.subplots(1, len(show), figsize=(3.2 * len(show), 3.4))
    for ax, i in zip(axs, show):
        draw_scene(ax, s)
        draw_paths(ax, plan.arrays[f"x0_step{i}"], s, fade=False)
        ax.set_title(f"step {i + 1}/{steps}")
    fig.suptitle(f"{name}, prior {prior}, paper preset: x̂0 during denoising")
    fig.tight_layout()
    fig.savefig(out / fname, dpi=70)
    plt.close(fig)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--weights", default=None)
    ap.add_argument("--preset", default="default")
    ap.add_argument("--out", default="docs/figures")
    args = ap.parse_args()
    start()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    rows = fig2(args, out)
    fig_swaps(
        args,
        out,
        [("swap-4", 0), ("swap-6", 0), ("swap-8", 0), ("swap-8", 1), ("swap-10", 0)],
        "fig3_swaps.png",
    )
    fig_swaps(args, out, [("obstacle-swap-4", 0), ("obstacle-swap-6", 0)], "fig4_obstacle_swaps.png")
    fig_denoising(args, out, "swap-8", "none", "fig5_denoising_no_prior.png")
    fig_denoising(args, out, "swap-8", "uniform-sparse:30", "fig5_denoising_us30.png")
    fig_denoising(args, out, "obstacle-swap-6", "uniform-sparse:6", "fig6_denoising_obstacles_us6.png")
    (out / "fig2_diversity.json").write_text(json.dumps(rows, indent=1))
    lines = ["| prior | diversity (mean pairwise distance, m) | collision-free samples |", "|---|---|---|"]
    lines += [f"| {r['prior']} | {r['diversity_m']:.3f} | {r['collision_free']}/64 |" for r in rows]
    (out / "fig2_diversity.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
