"""Controllability as numbers: homotopy classes of single-agent samples (paper Sec. V-B, Fig. 2).

    python scripts/model/controllability.py [--seeds 0-2] [--samples 64] [--weights default] [--out docs/controllability]

One robot's task in multimodal-1 (start (-3, 0), goal (3, 0), a disc at the origin between them and four
more obstacles), `--samples` copies in one batch with the collision term off, so they are candidate
solutions (the paper's setup; planner.sample_single_agent). Sampler: the `default` preset from pure noise
without the refine (as scripts/paper/figures.py draws Fig. 2), so the spread is the model's and the prior's.
Each sample's class is the side it passes of every obstacle centre (simplan.homotopy: sign of the swept
angle). Settings:
  none                       no prior
  line  prefix-ratio / uniform-sparse of the straight line (the paper's Fig. 2 priors; the line runs
        through the central disc, so it has no class of its own)
  north / south              a hand-made detour of one class (NORTH / SOUTH below), under Prefix-Ratio R and
                             Uniform-Sparse K at several strengths; target ≥ 90 % of samples in its class
Diversity per setting: number of classes, class entropy (bits), mean pairwise distance (m, Fig. 2's).
Writes OUT/<weights>.json (per seed) and OUT/<weights>.md.
"""

from __future__ import annotations

import argparse
import json
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import torch

from planners.diffusion.costs import CostConfig
from planners.diffusion.guided import guided_sample
from planners.diffusion.planner import DiffusionPlanner
from planners.diffusion.priors import make_prior
from simplan.bench import parse_seeds
from simplan.homotopy import class_labels, class_shares, entropy_bits
from simplan.prior import Prior, prefix_ratio_mask, uniform_sparse_mask
from simplan.scenario import builtin
from simplan.startup import start

SCENARIO = "multimodal-1"
# Detours of one class each, as via points (m); ≥ 0.64 m from every obstacle surface (robot radius 0.3).
# Obstacle order: centre disc, NW disc, SE disc, north box, south box. NORTH passes above all five
# (class '-----'), SOUTH below all five ('+++++'); unconditioned samples take each 14–24 % of the time.
NORTH = ((-3.0, 0.0), (-2.8, 2.0), (-1.6, 3.5), (0.0, 3.9), (1.6, 3.5), (2.8, 2.0), (3.0, 0.0))
SOUTH = tuple((x, -y) for x, y in NORTH)
DETOURS = {"north": NORTH, "south": SOUTH}
PREFIX = (0.1, 0.25, 0.5, 0.75, 1.0)
SPARSE = (3, 6, 15, 30, 60)
LINE_PREFIX = (0.25, 0.5)  # the paper's Fig. 2 strengths (figures.py)
LINE_SPARSE = (6, 15)
# w_t ≥ floor to the clean end (SamplerConfig.prior_floor; the planner holds plan priors at 0.5): the
# paper's w_t falls to 0, and a whole-path mask alone then keeps only a third of samples in its class
FLOORS = (0.25, 0.5)
FLOOR_PREFIX = (0.5, 1.0)
FLOOR_SPARSE = (6, 15, 30, 60)


def detour(via, horizon: int) -> np.ndarray:
    """(T, 2): the polyline through `via`, cut into `horizon` waypoints evenly spaced along its length."""
    pts = np.asarray(via, float)
    u = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))]
    s = np.linspace(0.0, u[-1], horizon)
    return np.stack([np.interp(s, u, pts[:, 0]), np.interp(s, u, pts[:, 1])], axis=1)


def mean_pairwise_distance(samples: np.ndarray) -> float:
    """Fig. 2's diversity: mean over sample pairs of the waypoint-averaged distance (m)."""
    d = np.linalg.norm(samples[:, None] - samples[None], axis=-1).mean(-1)
    return float(d[np.triu_indices(len(samples), 1)].mean())


STRONG = (("prefix-ratio", 1.0), ("uniform-sparse", 30), ("uniform-sparse", 60))


def settings(strong_only: bool = False) -> list[tuple[str, str, float | None, float]]:
    """(family, kind, strength, floor): family none | line | north | south; kind prefix-ratio |
    uniform-sparse; floor the lower bound on w_t (0: the paper's schedule). strong_only: no prior and the
    detours' STRONG masks at floors 0 and FLOORS[-1] (a cheaper row for a second model)."""
    out = [("none", "none", None, 0.0)]
    if strong_only:
        return out + [(f, k, st, fl) for f in DETOURS for fl in (0.0, FLOORS[-1]) for k, st in STRONG]
    out += [("line", "prefix-ratio", r, 0.0) for r in LINE_PREFIX]
    out += [("line", "uniform-sparse", k, 0.0) for k in LINE_SPARSE]
    for family in DETOURS:
        out += [(family, "prefix-ratio", r, 0.0) for r in PREFIX]
        out += [(family, "uniform-sparse", k, 0.0) for k in SPARSE]
        for floor in FLOORS:
            out += [(family, "prefix-ratio", r, floor) for r in FLOOR_PREFIX]
            out += [(family, "uniform-sparse", k, floor) for k in FLOOR_SPARSE]
    return out


def make_setting_prior(family, kind, strength, task, horizon) -> Prior | None:
    if family == "none":
        return None
    spec = f"{kind}:{strength:g}"
    if family == "line":
        return make_prior(spec, task, horizon)
    mask = prefix_ratio_mask(horizon, strength) if kind == "prefix-ratio" else uniform_sparse_mask(horizon, int(strength))
    m = task.n_robots
    path = detour(DETOURS[family], horizon)
    return Prior(trajectory=np.repeat(path[None], m, 0), mask=np.broadcast_to(mask, (m, horizon)).copy(),
                 spec=f"{family} {spec}")


def single_agent_planner(weights: str | None) -> DiffusionPlanner:
    """The default preset from pure noise, no refine (Fig. 2's sampler)."""
    planner = DiffusionPlanner(preset="default", weights=weights)
    planner.config = replace(planner.config, start_level=None, refine_iters=0)
    return planner


def sample(planner: DiffusionPlanner, task, prior: Prior | None, seed: int, floor: float = 0.0) -> np.ndarray:
    """`task`'s robots are copies of one robot (no collision term): what sample_single_agent does, with
    any Prior object instead of a --prior spec."""
    config = replace(planner.config.with_costs(CostConfig.without_collision), prior_floor=floor)
    result = guided_sample(
        planner.model, planner.schedule, task.starts, task.goals, task.obstacle_field, prior, config,
        torch.Generator().manual_seed(int(seed)), horizon=planner.horizon,
    )
    return result.positions


def single_agent_task(samples: int):
    s = builtin(SCENARIO)
    return s, replace(s, name=f"{s.name}-x{samples}", starts=s.starts[[0] * samples], goals=s.goals[[0] * samples])


def evaluate(positions: np.ndarray, scenario, target: str | None) -> dict:
    centres = np.array([o.center for o in scenario.obstacles])
    labels = class_labels(positions, centres)
    clear = scenario.obstacle_field.sdf(positions.reshape(-1, 2)).reshape(len(positions), -1).min(1)
    return {
        "shares": class_shares(labels),
        "in_target": None if target is None else float(np.mean([lab == target for lab in labels])),
        # the coarsest part of the class: which side of the central disc (the first obstacle)
        "target_centre_side": None if target is None else float(np.mean([lab[0] == target[0] for lab in labels])),
        "classes": len(set(labels)),
        "entropy_bits": entropy_bits(labels),
        "pairwise_m": mean_pairwise_distance(positions),
        "collision_free": float((clear > scenario.robot_radius).mean()),
    }


def run(weights: str | None, seeds, samples: int, strong_only: bool = False) -> list[dict]:
    scenario, task = single_agent_task(samples)
    centres = np.array([o.center for o in scenario.obstacles])
    targets = {f: class_labels(detour(v, 60)[None], centres)[0] for f, v in DETOURS.items()}
    planner = single_agent_planner(weights)
    rows = []
    for family, kind, strength, floor in settings(strong_only):
        prior = make_setting_prior(family, kind, strength, task, planner.horizon)
        for seed in seeds:
            t0 = time.process_time()
            pos = sample(planner, task, prior, seed, floor)
            row = {"family": family, "kind": kind, "strength": strength, "floor": floor, "seed": seed,
                   "samples": len(pos), "target": targets.get(family), "cpu_s": time.process_time() - t0,
                   **evaluate(pos, scenario, targets.get(family))}
            rows.append(row)
            print(json.dumps({k: v for k, v in row.items() if k != "shares"}), flush=True)
    return rows


def _mean(rows, key):
    v = np.array([r[key] for r in rows], float)
    return v.mean(), v.std()


def monotone(values) -> bool:
    """Non-increasing along the list."""
    return bool(np.all(np.diff(values) <= 1e-12))


def table(rows: list[dict], weights: str) -> str:
    seeds = sorted({r["seed"] for r in rows})
    lines = [f"### Weights `{weights}` (seeds {', '.join(map(str, seeds))}, {rows[0]['samples']} samples each; "
             "mean ± std over seeds)\n",
             "| prior | strength | w_t floor | in prior's class | side of the centre disc | classes | entropy (bits) "
             "| pairwise dist (m) | collision-free | top classes (pooled) |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    groups = {}
    for r in rows:
        groups.setdefault((r["family"], r["kind"], r["strength"], r["floor"]), []).append(r)
    for (family, kind, strength, floor), rs in groups.items():
        pooled = {}
        for r in rs:
            for lab, q in r["shares"].items():
                pooled[lab] = pooled.get(lab, 0.0) + q / len(rs)
        top = ", ".join(f"{lab} {q:.0%}" for lab, q in sorted(pooled.items(), key=lambda t: -t[1])[:4])
        cells = [f"{m:.2f} ± {s:.2f}" for m, s in (_mean(rs, k) for k in ("classes", "entropy_bits", "pairwise_m"))]
        target = "–" if rs[0]["in_target"] is None else "{:.1%} ± {:.1%}".format(*_mean(rs, "in_target"))
        centre = "–" if rs[0]["target_centre_side"] is None else "{:.1%}".format(_mean(rs, "target_centre_side")[0])
        name = "none" if family == "none" else f"{family} {kind}"
        lines.append(f"| {name} | {'' if strength is None else f'{strength:g}'} | {floor:g} | {target} | {centre} | "
                     + " | ".join(cells) + f" | {_mean(rs, 'collision_free')[0]:.0%} | {top} |")
    lines += ["", "Diversity non-increasing with prior strength? On the seed means (classes; entropy, bits; "
              "pairwise distance, m), from no prior up:", ""]
    none = groups[("none", "none", None, 0.0)]
    chains = []
    for family in ("line", *DETOURS):
        for kind in ("prefix-ratio", "uniform-sparse"):
            for floor in (0.0, *FLOORS):
                chain = [rs for (f, k, _, fl), rs in groups.items() if f == family and k == kind and fl == floor]
                if chain:
                    chains.append((f"{family} {kind}, floor {floor:g}, mask growing", [none] + chain))
    for family in DETOURS:
        for kind, strengths in (("prefix-ratio", FLOOR_PREFIX), ("uniform-sparse", FLOOR_SPARSE)):
            for st in strengths:
                chain = [groups[(family, kind, st, fl)] for fl in (0.0, *FLOORS) if (family, kind, st, fl) in groups]
                if len(chain) > 1:
                    chains.append((f"{family} {kind} {st:g}, floor growing 0 → {FLOORS[-1]:g}", [none] + chain))
    for label, chain in chains:
        verdict = []
        for key in ("classes", "entropy_bits", "pairwise_m"):
            means = [_mean(rs, key)[0] for rs in chain]
            verdict.append(f"{'yes' if monotone(means) else '**no**'} ({' → '.join(f'{m:.2f}' for m in means)})")
        lines.append(f"- {label}: " + "; ".join(verdict))
    return "\n".join(lines) + "\n"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="0-2")
    ap.add_argument("--samples", type=int, default=64)
    ap.add_argument("--weights", default="default", help="shipped model name or weights path")
    ap.add_argument("--out", default="docs/controllability")
    ap.add_argument("--strong-only", action="store_true", help="no prior and the strong detour priors only")
    args = ap.parse_args()
    start()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    tag = Path(args.weights).name
    rows = run(None if args.weights == "default" else args.weights, parse_seeds(args.seeds), args.samples, args.strong_only)
    (out / f"{tag}.json").write_text(json.dumps(rows, indent=1))
    text = table(rows, tag)
    (out / f"{tag}.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
