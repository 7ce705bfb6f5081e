"""Held-out measures of diffusion weights, one JSON row per weights file.

    python scripts/model/held_out.py --data data/val.npz planners/diffusion/weights/default [runs/x/weights ...]
    python scripts/model/held_out.py runs/v3/ckpt/step-*.json --rows runs/v3/held_out.jsonl --plot docs/training/v3_curve.png

With --rows the rows are appended to a JSONL file and weights already in it are skipped (a run's
checkpoints can be measured as they arrive); --plot draws every row of --rows against its steps_trained
(or --at-step: the run's init at 0).

ε-loss on held-out trajectories at a fixed set of (k, ε) draws (seed 0: every weights file sees the same
noise), overall and in three noise bands; then unconditional DDIM samples against the held-out data:
length 1-Wasserstein (m), mean ‖second difference‖ (m), step-length CV (the sample_quality.py measures).
Used by scripts/model/ablate.py during training and for docs/training.md.
"""

from __future__ import annotations

import argparse
import json

import numpy as np
import torch
from scipy.stats import wasserstein_distance

from planners.diffusion.process import DiffusionSchedule, ScheduleConfig, sample_ddim
from planners.diffusion.training import SCALE_M
from planners.diffusion.weights import load_weights
from simplan.outputs import emit_row

BANDS = ((0, 100), (100, 500), (500, 1000))  # low / mid / high noise (cosine K = 1000)


def load_held_out(path: str, n: int) -> torch.Tensor:
    with np.load(path) as f:
        return torch.from_numpy(f["trajectories"][:n].astype(np.float32))


def _noise(shape, g: torch.Generator) -> torch.Tensor:
    """Seeded ε with waypoint 0 (never noised: the start is pinned) zero."""
    eps = torch.randn(shape, generator=g)
    eps[:, 0] = 0.0
    return eps


def _predict_eps(model, xk: torch.Tensor, k: torch.Tensor, chunk: int = 500) -> torch.Tensor:
    """The network's ε for each noisy trajectory at its level, `chunk` trajectories per call."""
    return torch.cat([model(xb, kb) for xb, kb in zip(xk.split(chunk), k.split(chunk), strict=True)])


@torch.no_grad()
def eps_loss(model, schedule: DiffusionSchedule, x0: torch.Tensor, draws: int = 2, seed: int = 0) -> dict:
    """Mean ε-MSE over waypoints 1… (waypoint 0 is never noised) at fixed seeded k and ε."""
    g = torch.Generator().manual_seed(seed)
    x = x0.repeat(draws, 1, 1)
    k = torch.randint(0, schedule.K, (len(x),), generator=g)
    eps = _noise(x.shape, g)
    err = ((_predict_eps(model, schedule.q_sample(x, k, eps), k) - eps)[:, 1:] ** 2).mean(dim=(1, 2))
    out = {"eps_loss": float(err.mean())}
    for lo, hi in BANDS:
        m = (k >= lo) & (k < hi)
        out[f"eps_loss_k{lo}_{hi}"] = float(err[m].mean())
    return out


def sample_stats(traj_m: np.ndarray) -> dict:
    steps = np.linalg.norm(np.diff(traj_m, axis=1), axis=-1)
    second = np.linalg.norm(traj_m[:, 2:] - 2 * traj_m[:, 1:-1] + traj_m[:, :-2], axis=-1)
    return {
        "length": steps.sum(1),
        "second_diff_m": float(second.mean()),
        "step_cv": float((steps.std(1) / np.maximum(steps.mean(1), 1e-9)).mean()),
    }


@torch.no_grad()
def measure(model, meta: dict, x0: torch.Tensor, n_samples: int = 256, ddim_steps: int = 100) -> dict:
    schedule = DiffusionSchedule(ScheduleConfig.from_dict(meta.get("schedule", {})))
    row = {"steps_trained": meta.get("steps_trained"), "wall_time_s": meta.get("wall_time_s")}
    row.update(eps_loss(model, schedule, x0))
    row.update(sample_measures(model, schedule, x0, n_samples, ddim_steps))
    row.update(one_step_roughness(model, schedule, x0[:500]))
    return row


@torch.no_grad()
def sample_measures(
    model,
    schedule: DiffusionSchedule,
    x0: torch.Tensor,
    n_samples: int,
    ddim_steps: int,
    final_average: int = 0,
    eta: float = 0.0,
) -> dict:
    """`n_samples` unconditional DDIM samples (seed 0, x̂0 clipped at ±3) against the first n held-out;
    final_average = M: the sampler's last step averaged over M re-noisings (process.averaged_last_step);
    eta > 0: stochastic DDIM (1: the DDPM posterior variance)."""
    g = torch.Generator().manual_seed(0)
    xs = sample_ddim(
        model, schedule, (n_samples, 60, 2), ddim_steps, g, eta=eta, clip_x0=3.0, final_average=final_average
    )
    xs = xs.numpy() * SCALE_M
    s, h = sample_stats(xs), sample_stats(x0[:n_samples].numpy().astype(np.float64) * SCALE_M)
    return dict(
        length_w1_m=float(wasserstein_distance(s["length"], h["length"])),
        length_mean_m=float(s["length"].mean()),
        second_diff_m=s["second_diff_m"],
        step_cv=s["step_cv"],
        data_length_mean_m=float(h["length"].mean()),
        data_second_diff_m=h["second_diff_m"],
        data_step_cv=h["step_cv"],
    )


@torch.no_grad()
def one_step_roughness(model, schedule: DiffusionSchedule, x0: torch.Tensor, ks=(0, 2, 5, 10, 50), seed: int = 0) -> dict:
    """Where sample roughness comes from: held-out trajectories noised to level k (seeded ε), denoised in
    ONE step, x̂0 = (X_k − √(1−ᾱ_k) ε̂) / √ᾱ_k. Its mean ‖second difference‖ (m) is what the network leaves
    of the noise at that level; at k = 0 it bounds what a sampler's last step can deliver (every sampler
    ends with this step). Also the ε-MSE at each k."""
    out = {}
    for k in ks:
        eps = _noise(x0.shape, torch.Generator().manual_seed(seed + k))
        kk = torch.full((len(x0),), k, dtype=torch.long)
        xk = schedule.q_sample(x0, kk, eps)
        e = _predict_eps(model, xk, kk)
        x0_hat = schedule.predict_x0(xk, kk, e).numpy().astype(np.float64) * SCALE_M
        out[f"one_step_second_diff_m_k{k}"] = sample_stats(x0_hat)["second_diff_m"]
        out[f"eps_mse_k{k}"] = float(((e - eps)[:, 1:] ** 2).mean())
    return out


def length_w1_floor(x0: torch.Tensor, pool_path: str, n: int, draws: int = 20, seed: int = 0) -> dict:
    """The length W1 that the data generator itself scores against the first n held-out trajectories:
    W1 of `draws` random n-subsets of a second sample of the same generator (the training set, another
    seed) against them. A model's W1 at the same n is only meaningful against this floor (measured: at
    n = 256 the data scores about 0.65 m, above the issue's 0.5 m target)."""
    with np.load(pool_path) as f:
        pool = sample_stats(f["trajectories"].astype(np.float64) * SCALE_M)["length"]
    held = sample_stats(x0[:n].numpy().astype(np.float64) * SCALE_M)["length"]
    rng = np.random.default_rng(seed)
    w = [wasserstein_distance(pool[rng.choice(len(pool), n, replace=False)], held) for _ in range(draws)]
    return {"mean": float(np.mean(w)), "p95": float(np.percentile(w, 95)), "n": n, "draws": draws}


def plot_rows(rows: list[dict], png: str, label: str) -> None:
    """ε-loss, length W1 and roughness against steps_trained (the layout of docs/training/v2_curve.png)."""
    from matplotlib.figure import Figure
    from matplotlib.ticker import MaxNLocator

    rows = sorted(rows, key=lambda r: r.get("x_step", r["steps_trained"]))
    x = [r.get("x_step", r["steps_trained"]) for r in rows]
    fig = Figure(figsize=(9.6, 3.4))
    panels = (
        ("eps_loss", "held-out ε-MSE", None),
        ("length_w1_m", "length W1 (m)", 0.5),
        ("second_diff_m", "mean ‖second diff‖ (m)", 2 * rows[0]["data_second_diff_m"]),
    )
    for i, (key, title, target) in enumerate(panels):
        ax = fig.add_subplot(1, 3, i + 1)
        ax.plot(x, [r[key] for r in rows], marker="o")
        if target is not None:
            ax.axhline(target, color="tab:red", ls="--", lw=1, label="target")
            ax.legend(fontsize=8)
        ax.set_title(title, fontsize=9)
        ax.set_xlabel(label)
        ax.xaxis.set_major_locator(MaxNLocator(4))
        ax.grid(alpha=0.3)
        ax.tick_params(labelsize=8)
    fig.tight_layout()
    fig.savefig(png, dpi=80)


def main() -> None:
    from pathlib import Path

    from simplan.startup import start

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("weights", nargs="+")
    ap.add_argument("--data", default="data/val.npz")
    ap.add_argument("--n", type=int, default=1000, help="held-out trajectories for the ε-loss")
    ap.add_argument("--samples", type=int, default=256)
    ap.add_argument("--ddim-steps", type=int, default=100)
    ap.add_argument("--rows", help="JSONL file: append each row, skip weights already in it")
    ap.add_argument("--plot", help="PNG: the curve of every row in --rows against steps_trained")
    ap.add_argument("--xlabel", default="fine-tuning step")
    ap.add_argument("--at-step", type=int, help="plot these weights at this step (e.g. 0: a run's init)")
    args = ap.parse_args()
    start()
    rows_path = Path(args.rows) if args.rows else None
    done = []
    if rows_path is not None and rows_path.is_file():
        done = [json.loads(line) for line in rows_path.read_text().splitlines() if line.strip()]
    seen = {r["weights"] for r in done}
    x0 = load_held_out(args.data, args.n)
    for w in args.weights:
        if w in seen:
            continue
        model, meta = load_weights(w)
        row = {"weights": w, **measure(model, meta, x0, args.samples, args.ddim_steps)}
        if args.at_step is not None:
            row["x_step"] = args.at_step
        emit_row(row, rows_path)
        done.append(row)
    if args.plot:
        plot_rows(done, args.plot, args.xlabel)


if __name__ == "__main__":
    main()
