"""`simplan train`: plugged into the core CLI through the `simplan.commands` entry-point group."""

from __future__ import annotations

import argparse
import sys
from dataclasses import replace

from planners.diffusion.objective import AUGMENTS, PREDICTIONS
from planners.diffusion.training import TrainConfig
from simplan import limits
from simplan.option_types import option_float, option_int, option_text


def add_train_command(subparsers) -> argparse.ArgumentParser:
    cpu = TrainConfig()
    paper = TrainConfig.paper()
    p = subparsers.add_parser(
        "train",
        help="train the diffusion planner's U-Net on a trajectory dataset",
        description=(
            "Train the ε-prediction U-Net on a dataset written by 'simplan dataset'. "
            f"Default is the CPU config (dim {cpu.model.dim}, {cpu.steps} steps); --paper is the paper's "
            f"(dim {paper.model.dim}, {paper.steps} steps). Writes OUT/weights.safetensors + weights.json, "
            "loss.png, samples.png, and a checkpoint every --checkpoint-every steps (resume with --resume)."
        ),
    )
    p.add_argument("--data", type=option_text, required=True, metavar="PATH", help=".npz with 'trajectories' (M, 60, 2)")
    p.add_argument("--out", type=option_text, required=True, metavar="DIR", help="output directory (new or empty, or --resume)")
    p.add_argument(
        "--steps", type=option_int(1, 10_000_000), metavar="N", help=f"training steps (default {cpu.steps}; --paper {paper.steps})"
    )
    p.add_argument("--paper", action="store_true", help="paper config: dim 64, 150k steps")
    p.add_argument(
        "--dim", type=option_int(8, 256), metavar="D", help=f"U-Net base channels (default {cpu.model.dim}; paper 64)"
    )
    p.add_argument(
        "--lr", type=option_float(0.0, 1.0, open_lo=True), metavar="LR", help=f"Adam learning rate (default {cpu.lr:g}, paper 1e-4)"
    )
    p.add_argument("--batch", type=option_int(1, 65_536), metavar="B", help=f"batch size (default {cpu.batch})")
    p.add_argument("--seed", type=option_int(0, limits.SEED_MAX), metavar="S", help=f"seed (default {cpu.seed})")
    p.add_argument("--checkpoint-every", type=option_int(1, 10_000_000), metavar="N", help=f"default {cpu.checkpoint_every}")
    p.add_argument("--device", type=option_text, default="cpu", help="cpu or cuda (default cpu)")
    p.add_argument("--augment", choices=AUGMENTS, help="random orthogonal map of each trajectory's start-centred "
                   "frame: d4 (quarter turns, mirrors) or rotate (any angle, mirrors); default none")
    p.add_argument("--prediction", choices=PREDICTIONS, help="network output: eps (default), x0 or v")
    p.add_argument("--min-snr-gamma", type=option_float(0.0, 1e6), metavar="G", help="min-SNR-γ loss weighting (0: off, the default)")
    p.add_argument("--low-k-fraction", type=option_float(0.0, 1.0), metavar="F", help="share of training noise levels drawn from the lowest --low-k-max (default 0)")
    p.add_argument("--low-k-max", type=option_int(1, 100_000), metavar="N", help="see --low-k-fraction (default 100)")
    p.add_argument("--warmup", type=option_int(0, 10_000_000), metavar="N", help="linear lr warm-up steps (default 0)")
    p.add_argument("--lr-decay-steps", type=option_int(0, 10_000_000), metavar="N", help="cosine lr decay to --lr-min over N steps (default 0: constant)")
    p.add_argument("--lr-min", type=option_float(0.0, 1.0), metavar="LR", help="lr after the decay (default 0)")
    p.add_argument("--ema-decay", type=option_float(0.0, 0.999999), metavar="D", help=f"EMA decay (default {cpu.ema_decay})")
    p.add_argument("--ema-start", type=option_int(0, 10_000_000), metavar="N", help=f"EMA copies the weights before step N (default {cpu.ema_start})")
    p.add_argument("--init", type=option_text, metavar="WEIGHTS", help="start from these weights (fine-tune; same architecture)")
    p.add_argument("--threads", type=option_int(1, 256), metavar="N", help="CPU threads per pool (default: the thread policy, simplan/startup.py: 1 or OMP_NUM_THREADS)")
    p.add_argument("--resume", action="store_true", help="continue from OUT/checkpoint.safetensors")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=run_train)
    return p


def config_from_args(args) -> TrainConfig:
    cfg = TrainConfig.paper() if args.paper else TrainConfig()
    over = {"device": args.device}
    names = {"warmup": "warmup_steps", "init": "init_from"}
    for arg in ("steps", "batch", "lr", "seed", "checkpoint_every", "augment", "prediction", "min_snr_gamma",
                "low_k_fraction", "low_k_max",
                "warmup", "lr_decay_steps", "lr_min", "ema_decay", "ema_start", "init"):
        if getattr(args, arg) is not None:
            over[names.get(arg, arg)] = getattr(args, arg)
    if args.dim is not None:
        over["model"] = replace(cfg.model, dim=args.dim)
    return replace(cfg, **over)


def run_train(args) -> int:
    from planners.diffusion.training import train
    from simplan.errors import UserError
    from simplan.startup import apply_thread_policy

    if args.threads is not None:
        if args.threads <= 0:
            raise UserError(f"--threads must be positive, got {args.threads}")
        apply_thread_policy(args.threads)
    cfg = config_from_args(args)
    try:
        meta = train(args.data, args.out, cfg, resume=args.resume, progress=not args.quiet)
    except KeyboardInterrupt:
        print(
            f"simplan: interrupted; continue from the last checkpoint with the same command plus --resume "
            f"({args.out}/checkpoint.safetensors)",
            file=sys.stderr,
        )
        return 130
    print(
        f"trained {meta['steps_trained']} steps in {meta['wall_time_s']:.0f} s, "
        f"final loss {meta['final_loss']:.5f}; weights in {args.out}/weights.safetensors"
    )
    return 0
