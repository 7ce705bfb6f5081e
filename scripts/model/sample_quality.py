"""Sample quality of diffusion weights: held-out ε-loss and unconditional DDIM samples vs a held-out dataset.

    python scripts/model/sample_quality.py --data data/val.npz --out docs/sample_quality.md \
        planners/diffusion/weights/default planners/diffusion/weights/v2

With no weights: every shipped model (planners/diffusion/weights/*.json). Prints one JSON row per weights
file and with --out writes the markdown page (one row each, the held-out data's own numbers alongside):
held-out ε-loss at fixed draws, the length-distribution distance (1-Wasserstein, metres), mean ‖second
difference‖ (smoothness, metres) and mean step-length spread (CV). Measures: scripts/model/held_out.py.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from held_out import load_held_out, measure  # this folder's helper

from planners.diffusion.weights import DEFAULT_DIR, load_weights, read_meta
from simplan.startup import start


def paper_table1(name: str) -> str:
    """'successes/cells (seeds)' of the paper preset's Table I for a shipped model, from its docs folder
    (docs/table1-paper for default, docs/table1-paper-NAME otherwise; scripts/paper/table1.py)."""
    folder = Path("docs") / ("table1-paper" if name == "default" else f"table1-paper-{name}")
    cells = sorted((folder / "cells").glob("*.json"))
    if not cells:
        return "not run"
    reports = [json.loads(c.read_text()) for c in cells]
    seeds = sorted({r["seed"] for r in reports})
    return f"{sum(bool(r['success']) for r in reports)}/{len(reports)} (seeds {seeds[0]}-{seeds[-1]}, `{folder}`)"


def total_steps(meta: dict, depth: int = 0) -> int:
    """Steps trained in all: a fine-tune's own steps plus its init's (followed through the records)."""
    init = meta.get("train_config", {}).get("init_from")
    if not init or depth > 10:
        return int(meta.get("steps_trained") or 0)
    return int(meta.get("steps_trained") or 0) + total_steps(read_meta(init), depth + 1)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("weights", nargs="*", help="weights paths (default: every shipped model)")
    ap.add_argument("--data", default="data/val.npz")
    ap.add_argument("--n", type=int, default=256, help="unconditional samples (and held-out trajectories)")
    ap.add_argument("--steps", type=int, default=100, help="DDIM steps")
    ap.add_argument("--out", default=None, help="write the markdown page here")
    args = ap.parse_args()
    start()
    names = args.weights or [str(p.with_suffix("")) for p in sorted(DEFAULT_DIR.glob("*.json"))]
    x0 = load_held_out(args.data, 1000)
    rows = []
    for w in names:
        model, meta = load_weights(w)
        init = meta.get("train_config", {}).get("init_from")
        # a fine-tune: steps on top of its init's
        init = f" after `{Path(init).name}` ({total_steps(meta):,} in all)" if init else ""
        rows.append({"weights": w, "init": init, **measure(model, meta, x0, args.n, args.steps)})
        print(json.dumps(rows[-1]))
    if not args.out:
        return
    h = rows[0]
    lines = [
        "# Sample quality of the shipped models",
        "",
        f"Held-out set `{args.data}` (`simplan dataset --n 1000 --seed 1`). ε-loss: mean ε-MSE of 1000 held-out",
        "trajectories × 2 seeded (k, ε) draws, the same draws for every model (bands: k < 100, 100–499, ≥ 500).",
        f"Samples: {args.n} unconditional DDIM-{args.steps} samples (seed 0, x̂0 clipped at ±3) against the first",
        f"{args.n} held-out trajectories. Targets (issue #13): length W1 ≤ 0.5 m, second difference ≤ 2× the data's.",
        "",
        "| weights | steps trained | held-out ε-loss (k<100 / 100–499 / ≥500) | length W1 (m) | mean length (m) "
        "| mean ‖second diff‖ (m) | step-length CV | `--preset paper` Table I: contact-free, goals reached |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| `{Path(r['weights']).name}` | {r['steps_trained']}{r['init']} | {r['eps_loss']:.5f} ({r['eps_loss_k0_100']:.4f} / "
            f"{r['eps_loss_k100_500']:.4f} / {r['eps_loss_k500_1000']:.4f}) | **{r['length_w1_m']:.3f}** "
            f"| {r['length_mean_m']:.3f} | **{r['second_diff_m']:.4f}** | {r['step_cv']:.3f} "
            f"| {paper_table1(Path(r['weights']).name)} |"
        )
    lines.append(
        f"| held-out data | – | – | 0 | {h['data_length_mean_m']:.3f} | {h['data_second_diff_m']:.4f} "
        f"| {h['data_step_cv']:.3f} | – |"
    )
    lines += [
        "",
        "_Reproduce: `python scripts/model/sample_quality.py --data data/val.npz --out docs/sample_quality.md`_",
    ]
    Path(args.out).write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
