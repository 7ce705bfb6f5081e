"""Issue #11's hostile and careless inputs through the real CLI, one subprocess each (10 s limit).

For every case: exit code (and whether it is the expected one), stderr lines, wall time, peak RSS of
the child (os.wait4; this process stays small, since a child's peak counts from its parent's size at
fork), and files that appeared outside the output folders. Each case runs in a fresh
temporary working directory. Prints a markdown table (quoted in docs/input-contract.md).

    python scripts/bench/hostile_inputs.py [--only SUBSTRING] [--timeout 10]
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml

SWAP2 = [{"start": [-3, 0], "goal": [3, 0]}, {"start": [3, 0], "goal": [-3, 0]}]


def scene(**over) -> dict:
    return {"name": "s", "robots": SWAP2, **over}


def write_yaml(d: dict):
    return lambda cwd: (cwd / "s.yaml").write_text(yaml.safe_dump(d))


def write_text(name: str, text: str):
    return lambda cwd: (cwd / name).write_text(text)


def write_plan(positions=None, dt=0.1, info=None, **extra):
    def make(cwd: Path):
        p = np.stack([np.linspace([-3, 0], [3, 0], 61), np.linspace([3, 0], [-3, 0], 61)]) if positions is None else positions
        arrays = {"positions": p, "dt": dt, **extra}
        if info is not None:
            arrays["info"] = np.array(info)
        np.savez(cwd / "p.npz", **arrays)

    return make


def write_weights(**changes):
    """A copy of the shipped weights with its JSON record changed."""

    def make(cwd: Path):
        import importlib.util

        # found without importing planners.diffusion (torch): a child's peak RSS counts from the
        # parent's size at fork, so this process stays small
        spec = importlib.util.find_spec("planners.diffusion")
        DEFAULT_DIR = Path(next(iter(spec.submodule_search_locations))) / "weights"
        meta = json.loads((DEFAULT_DIR / "default.json").read_text())
        for key, value in changes.items():
            target = meta
            *path, last = key.split(".")
            for k in path:
                target = target[k]
            target[last] = value
        (cwd / "w.json").write_text(json.dumps(meta))
        os.symlink(DEFAULT_DIR / "default.safetensors", cwd / "w.safetensors")

    return make


def alias_bomb(cwd: Path) -> None:
    lines = ['a0: &a0 ["x","x","x","x","x","x","x","x","x"]']
    lines += [f"a{i}: &a{i} [{','.join([f'*a{i - 1}'] * 9)}]" for i in range(1, 10)]
    lines += ["robots: *a9"]
    (cwd / "s.yaml").write_text("\n".join(lines) + "\n")


def huge_int_scene(cwd: Path) -> None:
    (cwd / "s.yaml").write_text("robots:\n  - {start: [" + "9" * 400 + ", 0], goal: [3, 0]}\n")


INJECT = 'x"><option><flag contact="disable"/></option><!--'
P = ["--planner", "straight"]
# (label, argv after `simplan`, setup, expected exit codes, extra env)
CASES = [
    ("name injects <option><flag contact=disable/>", ["run", "s.yaml", *P], write_yaml(scene(name=INJECT)), {1}, {}),
    ("name with quote, <, &", ["run", "s.yaml", *P], write_yaml(scene(name='a"<b&c')), {1}, {}),
    ("name with NUL", ["run", "s.yaml", *P], write_yaml(scene(name="a\0b")), {2}, {}),
    ("name ../../../escaped (default folder)", ["run", "s.yaml", *P], write_yaml(scene(name="../../../escaped")), {1}, {}),
    ("absolute name /tmp/x (default folder)", ["run", "s.yaml", *P], write_yaml(scene(name="/tmp/hostile-abs")), {1}, {}),
    ("300-character name", ["run", "s.yaml", *P], write_yaml(scene(name="n" * 300)), {2}, {}),
    ("one robot: multimodal-1, straight", ["run", "multimodal-1", *P], None, {1}, {}),
    ("one robot: multimodal-1, diffusion fast", ["run", "multimodal-1", "--preset", "fast"], None, {0, 1}, {}),
    ("YAML alias bomb", ["run", "s.yaml", *P], alias_bomb, {2}, {}),
    ("duplicate YAML keys", ["run", "s.yaml", *P], write_text("s.yaml", "robot_radius: 0.3\nrobot_radius: 0.2\nrobots: []\n"), {2}, {}),
    ("coordinate 1e308", ["run", "s.yaml", *P], write_yaml(scene(robots=[{"start": [1e308, 0], "goal": [3, 0]}])), {2}, {}),
    ("400-digit integer coordinate", ["run", "s.yaml", *P], huge_int_scene, {2}, {}),
    ("robot_radius 1e-9", ["run", "s.yaml", *P], write_yaml(scene(robot_radius=1e-9)), {2}, {}),
    ("v_max 1e-6", ["run", "s.yaml", *P], write_yaml(scene(limits={"v_max": 1e-6})), {2}, {}),
    ("obstacle 5 km away (default planner)", ["plan", "s.yaml", "-o", "p.npz"],
     write_yaml(scene(obstacles=[{"type": "circle", "center": [5000, 0], "radius": 1}])), {2}, {}),
    ("swap-100000000", ["plan", "swap-100000000", "-o", "p.npz", *P], None, {2}, {}),
    ("plan swap-500 --preset fast", ["plan", "swap-500", "-o", "p.npz", "--preset", "fast"], None, {2}, {}),
    ("seed beyond 64 bits", ["plan", "swap-2", "-o", "p.npz", *P, "--seed", str(2**70)], None, {2}, {}),
    ("negative seed", ["plan", "swap-2", "-o", "p.npz", *P, "--seed", "-1"], None, {2}, {}),
    ("plan dt = 1e6", ["execute", "swap-2", "p.npz"], write_plan(dt=1e6), {2}, {}),
    ("plan with a 100 km jump", ["execute", "swap-2", "p.npz"],
     write_plan(positions=np.array([[[-3, 0], [1e5, 0], [3, 0]], [[3, 0], [3, 1], [-3, 0]]], float)), {2}, {}),
    ("plan positions x 1e300", ["execute", "swap-2", "p.npz"],
     write_plan(positions=1e300 * np.ones((2, 5, 2))), {2}, {}),
    ("plan complex dt", ["execute", "swap-2", "p.npz"], write_plan(dt=np.complex128(0.1 + 1j)), {2}, {}),
    ("plan info not a mapping", ["execute", "swap-2", "p.npz"], write_plan(info="[1, 2]"), {2}, {}),
    ("plan pickled object array", ["execute", "swap-2", "p.npz"],
     write_plan(positions=np.array([None, 1], dtype=object)), {2}, {}),
    ("push of 1e10 m/s", ["run", "s.yaml", *P],
     write_yaml(scene(events=[{"type": "push", "time": 1.0, "robot": 0, "dv": [1e10, 0]}])), {2}, {}),
    ("push of 100 m/s (in bounds)", ["run", "s.yaml", *P],
     write_yaml(scene(events=[{"type": "push", "time": 1.0, "robot": 0, "dv": [100, 0]}])), {1}, {}),
    ("weights: horizon differs from model", ["plan", "swap-2", "-o", "p.npz", "--weights", "w"], write_weights(horizon=64), {2}, {}),
    ("weights: dt 0", ["plan", "swap-2", "-o", "p.npz", "--weights", "w"], write_weights(dt=0), {2}, {}),
    ("weights: scale_m 0", ["plan", "swap-2", "-o", "p.npz", "--weights", "w"], write_weights(scale_m=0), {2}, {}),
    ("weights: schedule K 10^12", ["plan", "swap-2", "-o", "p.npz", "--weights", "w"], write_weights(**{"schedule.K": 10**12}), {2}, {}),
    ("weights: width (dim) 80000", ["plan", "swap-2", "-o", "p.npz", "--weights", "w"], write_weights(**{"model.dim": 80000}), {2}, {}),
    ("weights: horizon 61 (not /4)", ["plan", "swap-2", "-o", "p.npz", "--weights", "w"],
     write_weights(horizon=61, **{"model.horizon": 61}), {2}, {}),
    ("--out on /proc", ["run", "swap-2", *P, "--out", "/proc/simplan-x"], None, {2}, {}),
    ("-o on /proc", ["plan", "swap-2", *P, "-o", "/proc/simplan-x.npz"], None, {2}, {}),
    ("--video on /proc", ["run", "swap-2", *P, "--video", "/proc/simplan-x.mp4"], None, {2}, {}),
    ("dataset --out on /proc", ["dataset", "--n", "10", "--out", "/proc/simplan-x.npz"], None, {2}, {}),
    ("MUJOCO_GL=bogus, no video", ["run", "swap-2", *P], None, {2}, {"MUJOCO_GL": "bogus"}),
    ("bench --out on a file", ["bench", "--scenarios", "swap-2", "--planners", "straight", "--seeds", "0", "--out", "f.txt"],
     write_text("f.txt", "mine\n"), {2}, {}),
    ("bench --seeds 0-100000000", ["bench", "--scenarios", "swap-2", "--planners", "straight", "--seeds", "0-100000000"], None, {2}, {}),
    ("bench --seeds 5-2", ["bench", "--scenarios", "swap-2", "--planners", "straight", "--seeds", "5-2"], None, {2}, {}),
    ("bench --timeout -1", ["bench", "--scenarios", "swap-2", "--planners", "straight", "--timeout", "-1"], None, {2}, {}),
    ("bench --timeout nan", ["bench", "--scenarios", "swap-2", "--planners", "straight", "--timeout", "nan"], None, {2}, {}),
    ("bench empty planner list", ["bench", "--scenarios", "swap-2", "--planners", ";", "--seeds", "0"], None, {2}, {}),
    ("bench empty scenario list", ["bench", "--scenarios", ",", "--planners", "straight", "--seeds", "0"], None, {2}, {}),
    ("bench bad variant option", ["bench", "--scenarios", "swap-2", "--planners", "straight:bogus=1", "--seeds", "0"], None, {2}, {}),
    ("bench into a folder of another spec", ["bench", "--scenarios", "swap-2", "--planners", "straight", "--seeds", "0", "--out", "b"],
     write_text("b/bench.json", json.dumps({"scenarios": ["swap-4"], "planners": ["orca"]})), {2}, {}),
    ("train --lr 1e30", ["train", "--data", "d.npz", "--out", "t", "--lr", "1e30"], None, {2}, {}),
    ("train --dim 80000", ["train", "--data", "d.npz", "--out", "t", "--dim", "80000"], None, {2}, {}),
    ("--replan-period nan", ["run", "swap-2", *P, "--closed-loop", "--replan-period", "nan"], None, {2}, {}),
    ('--planner ""', ["run", "swap-2", "--planner", ""], None, {2}, {}),
    ('--weights ""', ["run", "swap-2", "--weights", ""], None, {2}, {}),
    ('--prior ""', ["run", "swap-2", "--prior", ""], None, {2}, {}),
    ("obstacles: false", ["run", "s.yaml", *P], write_yaml(scene(obstacles=False)), {2}, {}),
    ("limits: 0", ["run", "s.yaml", *P], write_yaml(scene(limits=0)), {2}, {}),
    ("2e0 as a number", ["run", "s.yaml", *P], write_text("s.yaml", yaml.safe_dump(scene()) + "robot_radius: 3e-1\n"), {1}, {}),
    ("simplan with no arguments", [], None, {2}, {}),
]


def _setup_dirs(cwd: Path, setup) -> None:
    (cwd / "b").mkdir()
    if setup is not None:
        setup(cwd)


def run_case(argv, setup, env_extra, timeout: float) -> dict:
    with tempfile.TemporaryDirectory(prefix="hostile-") as tmp:
        cwd = Path(tmp)
        _setup_dirs(cwd, setup)
        before = {p for p in cwd.rglob("*")}
        env = dict(os.environ, **env_extra)
        env.pop("MUJOCO_GL", None) if "MUJOCO_GL" not in env_extra else None
        out, err = open(cwd / ".stdout", "w+"), open(cwd / ".stderr", "w+")
        t0 = time.perf_counter()
        proc = subprocess.Popen([sys.executable, "-m", "simplan.cli", *argv], cwd=cwd, env=env, stdout=out, stderr=err)
        rc, rss_kb, timed_out = None, 0, False
        while rc is None:
            pid, status, usage = os.wait4(proc.pid, os.WNOHANG)
            if pid:
                rc, rss_kb = os.waitstatus_to_exitcode(status), usage.ru_maxrss
                break
            if time.perf_counter() - t0 > timeout:
                proc.send_signal(signal.SIGKILL)
                _, status, usage = os.wait4(proc.pid, 0)
                rc, rss_kb, timed_out = "timeout", usage.ru_maxrss, True
                break
            time.sleep(0.02)
        proc.returncode = -1  # reaped by wait4; keep Popen from waiting again
        wall = time.perf_counter() - t0
        err.seek(0)
        # tqdm redraws with carriage returns; count the lines a terminal would keep
        lines = [ln.split("\r")[-1] for ln in err.read().splitlines()]
        lines = [ln for ln in lines if ln.strip()]
        out.close(), err.close()
        allowed = {cwd / n for n in ("runs", "b", "t", ".stdout", ".stderr", "p.npz")}
        stray = [
            str(p.relative_to(cwd))
            for p in cwd.rglob("*")
            if p not in before and not any(p == a or a in p.parents for a in allowed)
        ]
        escaped = Path("/tmp/escaped").exists() or Path(cwd.parent.parent / "escaped").exists()
        return {
            "rc": rc,
            "stderr_lines": len(lines),
            "traceback": any("Traceback" in ln for ln in lines),
            "first": lines[-1][:90] if lines else "",
            "wall_s": wall,
            "rss_mb": rss_kb / 1024,
            "stray": stray + (["../escaped"] if escaped else []),
            "timed_out": timed_out,
        }


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", default=None, help="run the cases whose label contains this")
    ap.add_argument("--timeout", type=float, default=10.0)
    args = ap.parse_args()
    print("| case | expected | exit | ok | stderr lines | wall (s) | peak RSS (MiB) | outside output |")
    print("|---|---|---|---|---|---|---|---|")
    failures = 0
    for label, argv, setup, expected, env in CASES:
        if args.only and args.only not in label:
            continue
        r = run_case(argv, setup, env, args.timeout)
        ok = (
            r["rc"] in expected
            and not r["traceback"]
            and (r["rc"] != 2 or r["stderr_lines"] == 1)
            and not r["stray"]
            and r["rss_mb"] < 2048
        )
        failures += not ok
        exp = "/".join(str(e) for e in sorted(expected))
        print(
            f"| {label} | {exp} | {r['rc']} | {'yes' if ok else '**no**'} | {r['stderr_lines']} | {r['wall_s']:.1f} "
            f"| {r['rss_mb']:.0f} | {', '.join(r['stray']) or '–'} |",
            flush=True,
        )
        if not ok:
            print(f"<!-- {label}: {r['first']} -->", flush=True)
    print(f"\n{failures} of the cases do not meet the contract", flush=True)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
