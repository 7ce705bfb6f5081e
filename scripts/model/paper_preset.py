"""Why `--preset paper` fails Table I: one change at a time to the paper's sampler, measured on the plans.

    python scripts/model/paper_preset.py [--cells swap-4:30,swap-8:30,swap-10:6] [--seeds 0-2]
        [--arms paper,eta0,...] [--weights default] [--out docs/paper_preset]

Every arm is the paper preset (300 DDIM steps from pure noise, its cost weights, η = 0.0025, prior
Uniform-Sparse K of the straight line, no goal pinning, no refine) with ONE thing changed (see ARMS). Per
plan, straight from the sampler (no MuJoCo): goal errors, the exact swept minimum centre distance, the plan
check (feasibility.check_plan: ≥ 2r + 5 cm, swept), path lengths, roughness, the last segment against the
median segment (a goal 'reached' by one jump), and, from x̂0ᵍ at every reverse step, the largest excursion
(blow-ups) and the worst goal error 100 and 10 steps before the end. 'plan ok' = check passed and every goal
within 0.1 m (the executor's goal tolerance): a plan that is not ok cannot succeed in MuJoCo.
Writes OUT/arms.json (one row per plan) and OUT/arms.md; CPU seconds are process time, machine shared.
"""

from __future__ import annotations

import argparse
import json
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from planners.diffusion.planner import DiffusionPlanner
from simplan.bench import parse_seeds
from simplan.feasibility import check_plan
from simplan.plan import min_pairwise_distance
from simplan.scenario import builtin
from simplan.startup import start

GOAL_TOL_M = 0.1  # simplan.pipeline's executed goal tolerance
PAPER_MEAN = {  # Table I mean lengths (scripts/paper/table1.py)
    (4, 30): 6.391, (4, 15): 6.594, (4, 6): 6.646, (6, 30): 6.558, (6, 15): 6.726, (6, 6): 7.277,
    (8, 30): 6.784, (8, 15): 6.900, (8, 6): 7.359, (10, 30): 8.796, (10, 15): 8.808, (10, 6): 8.917,
}


def _vel(scale):
    return lambda c: c.with_costs(lambda cc: replace(cc, vel=cc.vel * scale))


def _same(x):
    return x


# name → (what changes, SamplerConfig → SamplerConfig, Scenario → Scenario the planner sees; every
# measure is taken against the real scenario). The planner derives v_max from the scenario's limits and
# d_robot = 2r + 0.5 m from its radius, so those two arms change the scenario the planner is given.
ARMS = {
    "paper": ("the paper preset as shipped", _same, _same),
    "eta0": ("no cost guidance (η = 0): the prior alone", lambda c: replace(c, guidance_step=0.0), _same),
    "vel0": ("velocity term off (λ_vel = 0)", _vel(0.0), _same),
    "vel/40": ("λ_vel 0.2 → 0.005 (step × curvature 40 → 1)", _vel(1 / 40), _same),
    "vmax1.5": ("v_max 1 → 1.5 m/s (Table I's straight lines need 1.02–1.36 m/s)", _same,
                lambda s: replace(s, limits=replace(s.limits, v_max=1.5))),
    "drobot1.0": ("d_robot 1.1 → 1.0 m, the paper's number (planner radius 0.25)", _same,
                  lambda s: replace(s, robot_radius=0.25)),
    "noclip": ("no |x̂0| clip (the paper has none)", lambda c: replace(c, clip_x0=None), _same),
    "bounded": ("each waypoint's guidance move ≤ 0.2 m a step", lambda c: replace(c, max_guidance_m=0.2), _same),
    "world-step": ("η applied in world metres (step η∇C m, 1/100 of the data-frame step)",
                   lambda c: replace(c, guidance_step=c.guidance_step / c.scale**2), _same),
    "eta/10": ("η / 10 in the data frame", lambda c: replace(c, guidance_step=c.guidance_step / 10), _same),
    "eta×4": ("η × 4 in the data frame", lambda c: replace(c, guidance_step=c.guidance_step * 4), _same),
    "pin-goal": ("goal inpainted (last waypoint = goal after each step; not in the paper)",
                 lambda c: replace(c, pin_goal=True), _same),
    "floor0.5": ("prior weight held ≥ 0.5 to the clean end (w_t floor; the planner's plan priors)",
                 lambda c: replace(c, prior_floor=0.5), _same),
    "no-prior": ("no prior at all (cost guidance only)", _same, _same),
    "vel0+pin": ("velocity term off and goal inpainted", lambda c: replace(_vel(0.0)(c), pin_goal=True), _same),
    "ddpm": ("DDPM, all 1000 steps (stochastic posterior) instead of DDIM 300",
             lambda c: replace(c, method="ddpm"), _same),
}


def goal_restored(goal_cost: np.ndarray, snaps: dict, goals: np.ndarray, last: int = 100) -> float:
    """Over the last `last` reverse steps: the network's next x̂0 restores this share of the goal error that
    the guidance step removed (median; 0: it keeps the step, 1: it undoes it). From the goal term at x̂0 before
    each guidance step (the sampler's cost history) and at x̂0ᵍ after it (the snapshots); root-sum-square
    over robots."""
    steps = sorted(snaps)
    before = np.sqrt(np.asarray(goal_cost, float))
    after = np.array([np.sqrt(((snaps[i][:, -1] - goals) ** 2).sum()) for i in steps])
    i = np.arange(len(steps) - last, len(steps) - 1)
    removed = before[i] - after[i]
    ok = removed > 1e-9
    return float(np.median((before[i + 1][ok] - after[i][ok]) / removed[ok])) if ok.any() else float("nan")


def measure(pos: np.ndarray, snaps: dict, scenario, dt: float, goal_cost=None) -> dict:
    goal_err = np.linalg.norm(pos[:, -1] - scenario.goals, axis=-1)
    seg = np.linalg.norm(np.diff(pos, axis=1), axis=-1)
    check = check_plan(pos, scenario, dt)
    steps = sorted(snaps)
    reach = [float(np.abs(snaps[i] - scenario.starts[:, None]).max()) for i in steps]
    late = {f"goal_err_{d}_before_end": float(np.linalg.norm(snaps[steps[-1 - d]][:, -1] - scenario.goals, axis=-1).max())
            for d in (100, 10) if len(steps) > d}
    return {
        "goal_err_max": float(goal_err.max()),
        "goals_reached": int((goal_err <= GOAL_TOL_M).sum()),
        "robots": len(pos),
        "min_dist": min_pairwise_distance(pos)[0],
        "check_ok": bool(check["feasible"]),
        "plan_ok": bool(check["feasible"] and (goal_err <= GOAL_TOL_M).all()),
        "len_mean": float(seg.sum(1).mean()),
        "len_max": float(seg.sum(1).max()),
        "second_diff": float(np.linalg.norm(pos[:, 2:] - 2 * pos[:, 1:-1] + pos[:, :-2], axis=-1).mean()),
        "last_seg_ratio": float(np.median(seg[:, -1] / np.median(seg, axis=1))),
        "peak_excursion_m": max(reach),
        "peak_step": int(steps[int(np.argmax(reach))]),
        **late,
        **({} if goal_cost is None else {"goal_restored": goal_restored(goal_cost, snaps, scenario.goals)}),
    }


def run_arm(arm: str, cells, seeds, weights) -> list[dict]:
    what, change, scenario_change = ARMS[arm]
    rows = []
    for name, k in cells:
        scenario = builtin(name)
        prior_spec = "none" if arm == "no-prior" else f"uniform-sparse:{k}"
        probe = DiffusionPlanner(preset="paper", weights=weights)
        config = change(probe.config)
        n_steps = probe.schedule.K if config.method == "ddpm" else config.steps
        planner = DiffusionPlanner(preset="paper", prior=prior_spec, weights=weights, record_steps=range(n_steps))
        planner.config = change(planner.config)
        for seed in seeds:
            t0 = time.process_time()
            plan = planner.plan(scenario_change(scenario), seed=seed)
            cpu = time.process_time() - t0
            snaps = {i: plan.arrays[f"x0_step{i}"] for i in range(n_steps)}
            m = measure(plan.positions, snaps, scenario, plan.dt, plan.arrays["cost_goal"])
            rows.append({"arm": arm, "scenario": name, "waypoints": k, "seed": seed, "cpu_s": cpu, **m})
            print(json.dumps({key: (round(v, 3) if isinstance(v, float) else v) for key, v in rows[-1].items()}), flush=True)
    return rows


def summary(rows: list[dict]) -> str:
    lines = [
        "| arm | change | plans ok | goals reached | worst goal err, median (m) | min dist, median [worst] (m) "
        "| check ok | mean length ÷ paper | 2nd diff (m) | last seg ÷ median seg | peak excursion, median (m) "
        "| goal step undone | CPU s/plan |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for arm in [a for a in ARMS if any(r["arm"] == a for r in rows)]:
        rs = [r for r in rows if r["arm"] == arm]
        ratio = np.mean([r["len_mean"] / PAPER_MEAN[(int(r["scenario"].split("-")[1]), r["waypoints"])] for r in rs])
        md = [r["min_dist"] for r in rs]
        restored = [r["goal_restored"] for r in rs if "goal_restored" in r and np.isfinite(r["goal_restored"])]
        undone = f"{np.median(restored):.0%}" if restored else "–"
        lines.append(
            f"| {arm} | {ARMS[arm][0]} | {sum(r['plan_ok'] for r in rs)}/{len(rs)} "
            f"| {sum(r['goals_reached'] for r in rs)}/{sum(r['robots'] for r in rs)} "
            f"| {np.median([r['goal_err_max'] for r in rs]):.2f} | {np.median(md):.2f} [{min(md):.2f}] "
            f"| {sum(r['check_ok'] for r in rs)}/{len(rs)} | {ratio:.3g} "
            f"| {np.mean([r['second_diff'] for r in rs]):.3g} | {np.median([r['last_seg_ratio'] for r in rs]):.1f} "
            f"| {np.median([r['peak_excursion_m'] for r in rs]):.3g} | {undone} | {np.mean([r['cpu_s'] for r in rs]):.1f} |"
        )
    return "\n".join(lines) + "\n"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cells", default="swap-4:30,swap-8:30,swap-10:6")
    ap.add_argument("--seeds", default="0-2")
    ap.add_argument("--arms", default=",".join(a for a in ARMS if a != "ddpm"), help="default: all but ddpm")
    ap.add_argument("--weights", default=None, help="weights (default: the shipped default)")
    ap.add_argument("--out", default="docs/paper_preset")
    args = ap.parse_args()
    start()
    cells = [(c.split(":")[0], int(c.split(":")[1])) for c in args.cells.split(",")]
    seeds = parse_seeds(args.seeds)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    store = out / "arms.json"
    rows = json.loads(store.read_text()) if store.exists() else []
    tag = args.weights or "default"
    for arm in [a for a in args.arms.split(",") if a]:  # --arms '': only rewrite the tables
        if arm not in ARMS:
            raise SystemExit(f"unknown arm {arm!r} (choices: {', '.join(ARMS)})")
        rows = [r for r in rows if not (r["arm"] == arm and r.get("weights", "default") == tag)]
        rows += [{**r, "weights": tag} for r in run_arm(arm, cells, seeds, args.weights)]
        store.write_text(json.dumps(rows, indent=1))
    for w in dict.fromkeys(r.get("weights", "default") for r in rows):
        text = summary([r for r in rows if r.get("weights", "default") == w])
        (out / f"arms-{w}.md").write_text(text)
        print(f"weights {w}\n{text}")


if __name__ == "__main__":
    main()
