"""Sample quality of diffusion weights: unconditional DDIM samples vs a held-out dataset.

    python scripts/model/sample_quality.py --data data/val.npz [--weights runs/unet32/weights] [--n 256] [--steps 100]

Prints (and with --out writes as markdown) the length-distribution distance (1-Wasserstein, metres), mean
|second difference| (smoothness, metres), mean step length spread, and the start error, for the samples
and for the held-out data itself, so the numbers read side by side.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
import torch
from scipy.stats import wasserstein_distance

from planners.diffusion.process import DiffusionSchedule, ScheduleConfig, sample_ddim
from planners.diffusion.weights import load_default, load_weights
from simplan.startup import start

SCALE = 10.0


def stats(traj_m: np.ndarray) -> dict:
    """traj_m: (M, T, 2) metres."""
    steps = np.linalg.norm(np.diff(traj_m, axis=1), axis=-1)
    second = np.linalg.norm(traj_m[:, 2:] - 2 * traj_m[:, 1:-1] + traj_m[:, :-2], axis=-1)
    return {
        "length_mean_m": float(steps.sum(1).mean()),
        "smoothness_mean_abs_second_diff_m": float(second.mean()),
        "step_cv": float((steps.std(1) / np.maximum(steps.mean(1), 1e-9)).mean()),
        "start_error_max_m": float(np.abs(traj_m[:, 0]).max()),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", default="data/val.npz")
    ap.add_argument("--weights", default=None, help="weights path (default: the shipped weights)")
    ap.add_argument("--n", type=int, default=256)
    ap.add_argument("--steps", type=int, default=100)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", default=None, help="append a markdown section to this file")
    args = ap.parse_args()
    start()

    model, meta = load_weights(args.weights) if args.weights else load_default()
    schedule = DiffusionSchedule(ScheduleConfig.from_dict(meta.get("schedule", {})))
    g = torch.Generator().manual_seed(args.seed)
    samples = sample_ddim(model, schedule, (args.n, 60, 2), args.steps, g, clip_x0=3.0).numpy() * SCALE
    with np.load(args.data) as f:
        held = f["trajectories"][: args.n].astype(np.float64) * SCALE

    s_stats, h_stats = stats(samples), stats(held)
    len_s = np.linalg.norm(np.diff(samples, axis=1), axis=-1).sum(1)
    len_h = np.linalg.norm(np.diff(held, axis=1), axis=-1).sum(1)
    result = {
        "weights": args.weights or "shipped default",
        "steps_trained": meta.get("steps_trained"),
        "final_loss": meta.get("final_loss"),
        "ddim_steps": args.steps,
        "n": args.n,
        "length_w1_m": float(wasserstein_distance(len_s, len_h)),
        "samples": s_stats,
        "held_out": h_stats,
    }
    print(json.dumps(result, indent=2))
    if args.out:
        lines = [
            f"## Sample quality — {result['weights']} ({result['steps_trained']} steps, loss {result['final_loss']})",
            "",
            f"{args.n} unconditional DDIM-{args.steps} samples vs {args.n} held-out trajectories "
            f"(`{args.data}`). Length W1 distance: **{result['length_w1_m']:.3f} m**.",
            "",
            "| | mean length (m) | mean ‖second difference‖ (m) | step-length CV | max start error (m) |",
            "|---|---|---|---|---|",
        ]
        for label, st in (("samples", s_stats), ("held-out data", h_stats)):
            lines.append(
                f"| {label} | {st['length_mean_m']:.3f} | {st['smoothness_mean_abs_second_diff_m']:.4f} "
                f"| {st['step_cv']:.3f} | {st['start_error_max_m']:.2e} |"
            )
        with Path(args.out).open("a") as f:
            f.write("\n".join(lines) + "\n\n")


if __name__ == "__main__":
    main()
