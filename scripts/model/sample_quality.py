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
import hashlib
import json
from pathlib import Path

from held_out import (  # this folder's helper
    eps_loss,
    length_w1_floor,
    load_held_out,
    one_step_roughness,
    sample_measures,
)

from planners.diffusion.process import DiffusionSchedule, ScheduleConfig
from planners.diffusion.weights import DEFAULT_DIR, load_weights, read_meta
from simplan.outputs import emit_row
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
    # an unshipped intermediate stage is kept as its record only (tests/test_weights_lineage.py)
    parent = json.loads(Path(meta["init_record"]).read_text()) if meta.get("init_record") else read_meta(init)
    return int(meta.get("steps_trained") or 0) + total_steps(parent, depth + 1)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("weights", nargs="*", help="weights paths (default: every shipped model)")
    ap.add_argument("--data", default="data/val.npz")
    ap.add_argument(
        "--floor-data",
        default="data/train.npz",
        help="a second sample of the data generator: the W1 the data itself scores at the same n",
    )
    ap.add_argument("--n", type=int, default=1000, help="unconditional samples (and held-out trajectories)")
    ap.add_argument(
        "--steps", default="100,300", help="DDIM step counts, comma-separated (the first is the headline)"
    )
    ap.add_argument(
        "--final-average",
        type=int,
        default=16,
        help="one more column: the headline DDIM sampler with "
        "its last step averaged over M re-noisings (process.averaged_last_step; 0: none)",
    )
    ap.add_argument(
        "--etas",
        default="",
        help="DDIM η values > 0 for a second table (the headline step count; η = 0 is the main table, "
        "η = 1 is DDPM-like), comma-separated",
    )
    ap.add_argument(
        "--eta-weights",
        default="",
        help="names (e.g. v5,v6) to measure the η table for (default: every model on the page)",
    )
    ap.add_argument("--out", default=None, help="write the markdown page here")
    ap.add_argument(
        "--rows",
        default=None,
        help="JSONL cache: a model whose weights (sha256) and settings were "
        "measured before is not measured again (add one model to the page without redoing all)",
    )
    args = ap.parse_args()
    start()
    steps = [int(k) for k in args.steps.split(",")]
    names = args.weights or [str(p.with_suffix("")) for p in sorted(DEFAULT_DIR.glob("*.json"))]
    x0 = load_held_out(args.data, 1000)
    floor = length_w1_floor(x0, args.floor_data, args.n)
    floor["at_256"] = length_w1_floor(x0, args.floor_data, 256)  # the sample count this page used to use
    print(json.dumps({"length_w1_floor": floor}))
    cache_path = Path(args.rows) if args.rows else None
    cached = (
        [json.loads(line) for line in cache_path.read_text().splitlines()]
        if cache_path and cache_path.is_file()
        else []
    )
    settings = {"data": args.data, "n": args.n, "steps": steps, "final_average": args.final_average}
    rows = []
    for w in names:
        digest = hashlib.sha256(Path(w).with_suffix(".safetensors").read_bytes()).hexdigest()
        hit = [r for r in cached if r.get("sha256") == digest and r.get("settings") == settings]
        if hit:
            rows.append(hit[-1] | {"weights": w, "samples": {int(k): m for k, m in hit[-1]["samples"].items()}})
            continue
        model, meta = load_weights(w)
        schedule = DiffusionSchedule(ScheduleConfig.from_dict(meta.get("schedule", {})))
        init = meta.get("train_config", {}).get("init_from")
        # a fine-tune: steps on top of its init's
        name = Path(meta.get("init_record") or "").stem or Path(init or "").name
        init = f" after `{name}` ({total_steps(meta):,} in all)" if init else ""
        row = {
            "weights": w,
            "init": init,
            "steps_trained": meta.get("steps_trained"),
            **eps_loss(model, schedule, x0),
        }
        row["samples"] = {k: sample_measures(model, schedule, x0, args.n, k) for k in steps}
        if args.final_average:
            row["averaged"] = sample_measures(model, schedule, x0, args.n, steps[0], args.final_average)
        row["one_step"] = one_step_roughness(model, schedule, x0[:500], ks=(0,))
        row |= {"sha256": digest, "settings": settings}
        rows.append(row)
        emit_row(row, cache_path)
    etas = [float(e) for e in args.etas.split(",") if e.strip()]
    wanted = {n.strip() for n in args.eta_weights.split(",") if n.strip()}
    eta_rows = []
    for w in names:
        if not etas or (wanted and Path(w).name not in wanted):
            continue
        digest = hashlib.sha256(Path(w).with_suffix(".safetensors").read_bytes()).hexdigest()
        eta_settings = {"data": args.data, "n": args.n, "steps": steps[0], "etas": etas}
        hit = [r for r in cached if r.get("sha256") == digest and r.get("settings") == eta_settings]
        if hit:
            eta_rows.append(hit[-1] | {"weights": w})
            continue
        model, meta = load_weights(w)
        schedule = DiffusionSchedule(ScheduleConfig.from_dict(meta.get("schedule", {})))
        row = {"weights": w, "eta": {str(e): sample_measures(model, schedule, x0, args.n, steps[0], eta=e) for e in etas}}
        row |= {"sha256": digest, "settings": eta_settings}
        eta_rows.append(row)
        emit_row(row, cache_path)
    if args.out:
        Path(args.out).write_text(page(rows, floor, args, steps, eta_rows))


def eta_table(rows: list[dict], eta_rows: list[dict], steps: list[int]) -> list[str]:
    """The stochastic DDIM samplers (η > 0) beside the deterministic one (η = 0, the main table)."""
    if not eta_rows:
        return []
    etas = list(eta_rows[0]["eta"])
    main = {r["weights"]: r["samples"][steps[0]] for r in rows}
    lines = [
        "",
        f"**Stochastic DDIM** (DDIM-{steps[0]} with noise η > 0 injected at every step; η = 1 is the DDPM",
        "posterior variance, the plug-in posterior step of the paper's appendix). Length W1 (m) / mean length (m) /",
        "‖second diff‖ (m) and its ratio to the data's; η = 0 is the main table's headline column:",
        "",
        "| weights | " + " | ".join(f"η = {e}" for e in ["0", *etas]) + " |",
        "|---|" + "---|" * (len(etas) + 1),
    ]
    for r in eta_rows:
        ms = [main.get(r["weights"]), *(r["eta"][e] for e in etas)]
        cells = [
            "–"
            if m is None
            else f"{m['length_w1_m']:.3f} / {m['length_mean_m']:.3f} / **{m['second_diff_m']:.4f}** "
            f"({m['second_diff_m'] / m['data_second_diff_m']:.2f}×)"
            for m in ms
        ]
        lines.append(f"| `{Path(r['weights']).name}` | " + " | ".join(cells) + " |")
    lines += [
        "",
        "The noise injected at every step smooths the samples and also shortens them (mean length falls with",
        "η), so length W1 rises as roughness falls: the two targets pull in opposite directions along η, and",
        "a model meets both where its row has both W1 ≤ 0.5 m and a ratio ≤ 2×.",
    ]
    return lines


def page(rows: list[dict], floor: dict, args, steps: list[int], eta_rows: list[dict] = ()) -> str:
    h = rows[0]["samples"][steps[0]]
    lines = [
        "# Sample quality of the shipped models",
        "",
        f"Held-out set `{args.data}` (`simplan dataset --n 1000 --seed 1`). ε-loss: mean ε-MSE of 1000 held-out",
        "trajectories × 2 seeded (k, ε) draws, the same draws for every model (bands: k < 100, 100–499, ≥ 500).",
        f"Samples: {args.n} unconditional DDIM samples (seed 0, x̂0 clipped at ±3) against the first {args.n}",
        "held-out trajectories. Targets (issue #13): length W1 ≤ 0.5 m, second difference ≤ 2× the data's.",
        "",
        f"**The W1 floor.** The data generator itself, {args.n} of its trajectories drawn from `{args.floor_data}`",
        f"(another seed) against the same {args.n} held-out ones, scores length W1 **{floor['mean']:.3f} m** on",
        f"average (95th percentile {floor['p95']:.3f} m, {floor['draws']} draws): a model's W1 at this n means",
        f"something only against that floor. (At 256 samples, the size this page used before, the floor is "
        f"{floor['at_256']['mean']:.3f} m,",
        f"95th percentile {floor['at_256']['p95']:.3f} m: W1 figures at that size are mostly sampling noise.)",
        "",
        "| weights | steps trained | held-out ε-loss (k<100 / 100–499 / ≥500) | "
        + " | ".join(
            f"DDIM-{k}: length W1 (m) / mean length (m) / ‖second diff‖ (m) / step CV" for k in steps
        )
        + (
            f" | DDIM-{steps[0]}, last step averaged ×{args.final_average}: length W1 / ‖second diff‖ (m)"
            if args.final_average
            else ""
        )
        + " | one-step x̂0 from k = 0: ‖second diff‖ (m) / ε-MSE | `--preset paper` Table I: contact-free, goals reached |",
        "|---|---|---|" + "---|" * (len(steps) + bool(args.final_average)) + "---|---|",
    ]
    for r in rows:
        cells = [
            f"**{m['length_w1_m']:.3f}** / {m['length_mean_m']:.3f} / **{m['second_diff_m']:.4f}** / {m['step_cv']:.3f}"
            for m in (r["samples"][k] for k in steps)
        ]
        lines.append(
            f"| `{Path(r['weights']).name}` | {r['steps_trained']}{r['init']} | {r['eps_loss']:.5f} ({r['eps_loss_k0_100']:.4f} / "
            f"{r['eps_loss_k100_500']:.4f} / {r['eps_loss_k500_1000']:.4f}) | "
            + " | ".join(cells)
            + (
                f" | {r['averaged']['length_w1_m']:.3f} / **{r['averaged']['second_diff_m']:.4f}**"
                if args.final_average
                else ""
            )
            + f" | {r['one_step']['one_step_second_diff_m_k0']:.4f} / {r['one_step']['eps_mse_k0']:.4f}"
            + f" | {paper_table1(Path(r['weights']).name)} |"
        )
    data = f"{floor['mean']:.3f} (floor) / {h['data_length_mean_m']:.3f} / {h['data_second_diff_m']:.4f} / {h['data_step_cv']:.3f}"
    averaged = [f"{floor['mean']:.3f} (floor) / {h['data_second_diff_m']:.4f}"] if args.final_average else []
    lines.append(
        "| held-out data | – | – | "
        + " | ".join([data] * len(steps) + averaged)
        + f" | {h['data_second_diff_m']:.4f} / 0 | – |"
    )
    lines += eta_table(rows, list(eta_rows), steps)
    lines += [
        "",
        "**Where the roughness comes from.** The one-step column noises the first 500 held-out trajectories to",
        "the lowest noise level (k = 0, σ = 0.064 m) and denoises them in one network call: what is left above",
        "the data's own roughness is the network's error at the step every sampler ends with. It is most of",
        "the samples' roughness (compare the DDIM columns), so roughness is set by the network's accuracy at",
        "the smallest noise levels, not by the sampler's step count.",
        "",
        "**The averaged last step** (`sample_ddim(..., final_average=M)`, `process.averaged_last_step`): the",
        "finished sample re-noised to k = 0 M times with fresh ε, each denoised in one network call, and the M",
        "results averaged. It uses nothing but the network (an exact denoiser returns the sample unchanged)",
        "and shrinks the part of the last step's error that changes with ε; M more network calls per sample",
        "(16 on top of 100: +16 %). Reported beside the plain sampler, not instead of it; the planner's guided",
        "sampler does not use it.",
        "",
        "_Reproduce: `python scripts/model/sample_quality.py --data data/val.npz --out docs/sample_quality.md"
        " --rows docs/sample_quality.jsonl --etas 0.25,0.5,0.75,1 --eta-weights v4,v5`_",
    ]
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    main()
