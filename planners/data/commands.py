"""`simplan dataset`: generate the training set (and/or draw a preview of one).

Registered through the `simplan.commands` entry-point group; the core CLI calls `add_dataset_command`
with its subparsers and turns a UserError from `run_dataset` into one line and exit status 2.

    simplan dataset --n 20000 --out data/train.npz --seed 0 --workers 2     # training set
    simplan dataset --n 1000 --out data/val.npz --seed 1                     # held-out set
    simplan dataset --n 200000 --out data/big.npz --executor ray --address auto   # on a Ray cluster
    simplan dataset --data data/train.npz --preview preview.png              # look at a file
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from simplan import limits
from simplan.errors import UserError
from simplan.executors import add_executor_args, executor_from_args
from simplan.option_types import option_float, option_int, option_text


def add_dataset_command(subparsers) -> argparse.ArgumentParser:
    p = subparsers.add_parser(
        "dataset",
        help="generate single-robot training trajectories (random worlds, A*, trajopt)",
        description="Generate N single-robot trajectories in random worlds (A* + trajectory optimisation), "
        "T=60 points in the normalised frame, into one .npz; or preview an existing file.",
    )
    p.add_argument("--n", type=option_int(1, 10_000_000), default=20000, help="number of trajectories (default 20000)")
    p.add_argument("--out", type=option_text, default=None, help="output .npz (default data/train.npz; never overwritten)")
    p.add_argument("--seed", type=option_int(0, limits.SEED_MAX), default=0, help="base seed; use another one for a held-out set")
    add_executor_args(p, workers_help="parallel chunks (default 2)")
    p.add_argument("--chunk-size", type=option_int(1, 100_000), default=None, help="trajectories per seeded chunk (100)")
    p.add_argument(
        "--occupancy",
        type=option_float(0.0, 1.0),
        nargs=2,
        metavar=("MIN", "MAX"),
        default=None,
        help="obstacle area fraction of cluttered worlds (default 0.04 0.22)",
    )
    p.add_argument("--empty-fraction", type=option_float(0.0, 1.0), default=None, help="share of empty worlds (0.12)")
    p.add_argument("--sparse-fraction", type=option_float(0.0, 1.0), default=None, help="share of 1–4 obstacle worlds (0.18)")
    p.add_argument("--world-size", type=option_float(1.0, limits.ARENA_MAX), default=None, help="side of the square world, m (18)")
    p.add_argument("--min-distance", type=option_float(0.0, limits.ARENA_MAX, open_lo=True), default=None, help="start–goal distance min, m (3)")
    p.add_argument("--max-distance", type=option_float(0.0, limits.ARENA_MAX, open_lo=True), default=None, help="start–goal distance max, m (16.5)")
    p.add_argument("--data", type=option_text, default=None, help="an existing dataset to preview (with --preview)")
    p.add_argument("--preview", type=option_text, default=None, metavar="PNG", help="draw sample worlds and histograms")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=run_dataset)
    return p


def config_from_args(args):
    from dataclasses import replace

    from planners.data.dataset import DatasetConfig, with_overrides

    cfg = DatasetConfig(n=args.n, seed=args.seed)
    over = {
        k: v
        for k, v in (
            ("chunk_size", args.chunk_size),
            ("min_distance", args.min_distance),
            ("max_distance", args.max_distance),
        )
        if v is not None
    }
    cfg = replace(cfg, **over)
    return with_overrides(
        cfg,
        occupancy=tuple(args.occupancy) if args.occupancy else None,
        empty_fraction=args.empty_fraction,
        sparse_fraction=args.sparse_fraction,
        size=args.world_size,
    )


def _check_png(path: str) -> Path:
    from simplan.outputs import check_new_file

    return check_new_file(path, "--preview", (".png",))


def run_dataset(args) -> int:
    from planners.data.dataset import build_dataset

    png = _check_png(args.preview) if args.preview else None
    if args.data is not None:
        if png is None:
            raise UserError("--data only previews a file: add --preview PNG (or drop --data to generate)")
        if args.out is not None:
            raise UserError("give --data (preview a file) or --out (generate one), not both")
        from planners.data.preview import draw_preview

        print(f"preview: {draw_preview(args.data, png)}")
        return 0
    if args.n <= 0:
        raise UserError(f"--n must be > 0, got {args.n}")
    cfg = config_from_args(args)
    with executor_from_args(args) as executor:
        summary = build_dataset(cfg, args.out or "data/train.npz", progress=not args.quiet, executor=executor)
    print(json.dumps(summary, indent=1))
    if png is not None:
        from planners.data.preview import draw_preview

        print(f"preview: {draw_preview(summary['out'], png)}")
    return 0
