"""Held-out ε-loss and x̂0 error of several weight files, side by side (same seeded noise and timesteps).

    python scripts/model/compare_weights.py --data data/val.npz runs/a/weights runs/b/weights

Used to choose the model size for a training budget: train each candidate for the same wall time, then
compare here. Prints a markdown table.
"""

from __future__ import annotations

import argparse

import numpy as np
import torch

from planners.diffusion.process import DiffusionSchedule, ScheduleConfig
from planners.diffusion.weights import load_weights
from simplan.startup import start

LEVELS = (20, 100, 300, 600)


@torch.no_grad()
def evaluate(path: str, x0: torch.Tensor, seed: int = 0) -> dict:
    model, meta = load_weights(path)
    schedule = DiffusionSchedule(ScheduleConfig.from_dict(meta.get("schedule", {})))
    g = torch.Generator().manual_seed(seed)
    k = torch.randint(0, schedule.K, (len(x0),), generator=g)
    eps = torch.randn(x0.shape, generator=g)
    eps[:, 0] = 0.0
    loss = float(((model(schedule.q_sample(x0, k, eps), k) - eps)[:, 1:] ** 2).mean())
    errs = {}
    for level in LEVELS:
        kk = torch.full((len(x0),), level)
        xk = schedule.q_sample(x0, level, eps)
        x0_hat = schedule.predict_x0(xk, level, model(xk, kk))
        errs[level] = float(((x0_hat - x0) ** 2).mean().sqrt()) * 10.0  # metres
    params = sum(p.numel() for p in model.parameters())
    return {
        "path": path,
        "dim": meta["model"]["dim"],
        "params": params,
        "steps": meta.get("steps_trained"),
        "wall_s": meta.get("wall_time_s"),
        "val_loss": loss,
        "x0_rmse_m": errs,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("weights", nargs="+")
    ap.add_argument("--data", default="data/val.npz")
    ap.add_argument("--n", type=int, default=512)
    args = ap.parse_args()
    start()
    with np.load(args.data) as f:
        x0 = torch.tensor(f["trajectories"][: args.n])
    rows = [evaluate(w, x0) for w in args.weights]
    head = "| weights | dim | params | steps | wall (s) | held-out ε-loss | " + " | ".join(
        f"x̂0 RMSE at k={lv} (m)" for lv in LEVELS
    )
    print(head + " |")
    print("|---" * (6 + len(LEVELS)) + "|")
    for r in rows:
        wall = f"{r['wall_s']:.0f}" if r["wall_s"] else "–"
        print(
            f"| {r['path']} | {r['dim']} | {r['params'] / 1e6:.2f} M | {r['steps']} | {wall} | {r['val_loss']:.4f} | "
            + " | ".join(f"{r['x0_rmse_m'][lv]:.3f}" for lv in LEVELS)
            + " |"
        )


if __name__ == "__main__":
    main()
