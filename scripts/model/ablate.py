"""Training-recipe ablations at equal steps (≈ equal wall time: the options cost no measurable time per step),
each arm fine-tuning the same start weights, with its held-out curve.

    nice -n -10 python scripts/model/ablate.py --data data/train.npz --val data/val.npz \
        --init planners/diffusion/weights/default --steps 1500 --out runs/ablate [--arms base aug ...]

Every --every steps the arm's EMA weights are measured on the held-out set (scripts/model/held_out.py:
ε-loss at fixed draws); at the end also unconditional samples (length W1, roughness). Writes
OUT/ARM/curve.json and OUT/results.json, OUT/curves.png. Run one arm after another on the same core.
"""

from __future__ import annotations

import argparse
import json
import time
from dataclasses import replace
from pathlib import Path

import torch
from held_out import eps_loss, load_held_out, measure  # this folder's helper

from planners.diffusion.process import DiffusionSchedule, ScheduleConfig
from planners.diffusion.training import TrainConfig, train
from planners.diffusion.weights import load_weights, read_meta

ARMS = {
    "base": {},  # the shipped recipe continued: lr 2e-4, EMA 0.995, ε, no augmentation
    "aug": {"augment": "rotate"},
    "minsnr": {"min_snr_gamma": 5.0},
    "aug+minsnr": {"augment": "rotate", "min_snr_gamma": 5.0},
    "decay": {"lr_decay_steps": -1, "lr_min": 2e-5},  # -1: over the arm's steps
    "aug+decay": {"augment": "rotate", "lr_decay_steps": -1, "lr_min": 2e-5},
    "ema999": {"ema_decay": 0.999},
    "lowk": {"low_k_fraction": 0.3, "low_k_max": 100},
    "lowk+decay": {"low_k_fraction": 0.3, "low_k_max": 100, "lr_decay_steps": -1, "lr_min": 2e-5},
    # on top of the best recipe (lowk+decay): EMA decay, batch size (equal examples: steps × 128 / batch)
    "lowk+decay+ema999": {
        "low_k_fraction": 0.3,
        "low_k_max": 100,
        "lr_decay_steps": -1,
        "lr_min": 2e-5,
        "ema_decay": 0.999,
    },
    "lowk+decay+b64": {
        "low_k_fraction": 0.3,
        "low_k_max": 100,
        "lr_decay_steps": -1,
        "lr_min": 2e-5,
        "batch": 64,
    },
    "lowk+decay+b256": {
        "low_k_fraction": 0.3,
        "low_k_max": 100,
        "lr_decay_steps": -1,
        "lr_min": 2e-5,
        "batch": 256,
    },
}


def base_config(init: str, steps: int) -> TrainConfig:
    """The init's own recipe, continued: same lr, EMA decay, batch; warm-up for the fresh Adam state."""
    tc = read_meta(init)["train_config"]
    cfg = TrainConfig.from_dict(tc)
    return replace(
        cfg, steps=steps, init_from=init, ema_start=0, warmup_steps=100, checkpoint_every=250, seed=1
    )


def run_arm(name: str, args, x0: torch.Tensor) -> dict:
    over = dict(ARMS[name])
    base = base_config(args.init, args.steps)
    # an arm with its own batch gets the same number of training examples: steps × base batch / batch
    scale = base.batch / over.get("batch", base.batch)
    steps, every = round(args.steps * scale), round(args.every * scale)
    if over.get("lr_decay_steps") == -1:
        over["lr_decay_steps"] = steps
    cfg = replace(base, steps=steps, checkpoint_every=every, **over)
    out = Path(args.out) / name
    curve = []
    t0 = time.perf_counter()
    cpu0 = time.process_time()
    measure_cpu = 0.0  # CPU of the held-out checks, left out of train_cpu_s

    def measure_checkpoint(step, _loss):
        nonlocal measure_cpu
        if step % every == 0:
            c0 = time.process_time()
            model, meta = load_weights(out / "weights")
            sched = DiffusionSchedule(ScheduleConfig.from_dict(meta["schedule"]))
            point = {"step": step, "examples": step * cfg.batch, "wall_s": time.perf_counter() - t0}
            curve.append({**point, **eps_loss(model, sched, x0)})
            measure_cpu += time.process_time() - c0
            print(name, json.dumps(curve[-1]), flush=True)

    train(
        args.data,
        out,
        cfg,
        resume=(out / "checkpoint.safetensors").exists(),
        progress=False,
        callback=measure_checkpoint,
    )
    model, meta = load_weights(out / "weights")
    row = {
        "arm": name,
        "options": over,
        "train_wall_s": time.perf_counter() - t0,
        "steps": steps,
        "batch": cfg.batch,
        "train_cpu_s": time.process_time() - cpu0 - measure_cpu,
        **measure(model, meta, x0),
    }
    (out / "curve.json").write_text(json.dumps({"curve": curve, "final": row}, indent=1))
    return row


def plot(out: Path, names: list[str], start: dict) -> None:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6.4, 3.6))
    ax = fig.add_subplot()
    for name in names:
        c = json.loads((out / name / "curve.json").read_text())["curve"]
        ax.plot(
            [0] + [p.get("examples", p["step"] * 128) / 128 for p in c],
            [start["eps_loss"]] + [p["eps_loss"] for p in c],
            marker=".",
            label=name,
        )
    ax.set_xlabel("fine-tuning examples / 128 (= steps at batch 128)")
    ax.set_ylabel("held-out ε-MSE (fixed draws)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "curves.png", dpi=90)


def main() -> None:
    from simplan.startup import apply_thread_policy

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", default="data/train.npz")
    ap.add_argument("--val", default="data/val.npz")
    ap.add_argument("--init", default="planners/diffusion/weights/default")
    ap.add_argument("--steps", type=int, default=1500)
    ap.add_argument("--every", type=int, default=250)
    ap.add_argument("--out", default="runs/ablate")
    ap.add_argument(
        "--arms", nargs="+", default=["base", "aug", "minsnr", "aug+minsnr", "decay"], choices=ARMS
    )
    args = ap.parse_args()
    apply_thread_policy(1)
    x0 = load_held_out(args.val, 1000)
    model, meta = load_weights(args.init)
    start = {"arm": "start", **measure(model, meta, x0)}
    print("start", json.dumps(start), flush=True)
    rows = [start]
    for name in args.arms:
        rows.append(run_arm(name, args, x0))
        print("final", json.dumps(rows[-1]), flush=True)
        (Path(args.out) / "results.json").write_text(json.dumps(rows, indent=1))
        plot(Path(args.out), args.arms[: len(rows) - 1], start)


if __name__ == "__main__":
    main()
