"""Bench and dataset on a local Ray instance, with a worker killed mid-run, against the local pool.

Skipped without the extra (pip install -e '.[ray]'); CI installs it. One instance serves the session."""

import hashlib
import json
import os
import signal
import subprocess
import sys
import time
import uuid

import numpy as np

from planners.data.dataset import _prepare_chunks, build_dataset, generate_chunk, write_chunk
from simplan.bench import Variant, cell_key, load_cell, run_bench, run_cell, without_wall_times
from simplan.cli import main
from simplan.executors import RayExecutor
from simplan.loaders import load_scenario
from tests.test_dataset import tiny
from tests.worker_killer import WorkerKiller, processes_with_env, ray_task


def test_bench_on_ray_resumes_a_local_run_survives_a_killed_worker_and_matches(ray_local, tmp_path):
    straight = Variant("straight")
    local = run_bench(["swap-2", "swap-3"], [straight], [0], tmp_path, workers=2, progress=False)
    local_stamps = {p.name: p.stat().st_mtime_ns for p in (tmp_path / "cells").iterdir()}
    argv = ["bench", "--scenarios", "swap-2,swap-3", "--planners", "straight", "--seeds", "0-1",
            "--out", str(tmp_path), "--executor", "ray"]  # fmt: skip
    with WorkerKiller(ray_task("run_cell"), after=0.05) as killer:
        assert main(argv) == 0
    assert killer.killed  # a worker died mid-cell: Ray ran the cell again
    assert ray_local.is_initialized()  # an instance the CLI did not start is not its to stop
    assert {p.name: p.stat().st_mtime_ns for p in (tmp_path / "cells").glob("*seed0.json")} == local_stamps
    for scenario in ("swap-2", "swap-3"):
        for seed in (0, 1):
            rep = load_cell(tmp_path / "cells" / f"{cell_key(scenario, straight, seed)}.json")
            assert rep["error"] is None and rep["machine"]["cores"] >= 1
            ref = run_cell(load_scenario(scenario), scenario, straight, seed, 60.0)  # = a pool worker's
            assert without_wall_times(rep) == without_wall_times(json.loads(json.dumps(ref, default=float)))
    assert [r["success"] for r in local] == [False, False]  # straight lines collide head-on


def test_dataset_on_ray_is_byte_identical_to_the_local_pool(ray_local, tmp_path):
    reference = tmp_path / "local.npz"
    build_dataset(tiny(), reference, workers=2, progress=False)
    out = tmp_path / "ray.npz"
    write_chunk(_prepare_chunks(tiny(), out), 1, generate_chunk(tiny(), 1))  # a local run stopped here
    with WorkerKiller(ray_task("generate_chunk"), after=0.0) as killer, RayExecutor() as ex:
        summary = build_dataset(tiny(), out, progress=False, executor=ex)
    assert killer.killed
    assert summary["generated_now"] == 10 - 4
    assert hashlib.sha256(out.read_bytes()).digest() == hashlib.sha256(reference.read_bytes()).digest()
    with np.load(out) as f:
        assert f["trajectories"].shape == (10, 60, 2)


def test_ctrl_c_on_a_ray_bench_cancels_its_tasks_and_a_rerun_finishes(ray_local, tmp_path):
    """Ctrl-C on `simplan bench --executor ray`, as a user gives it: SIGINT to a CLI process of its own
    (never to this test process, whose session-wide Ray instance and pytest itself must not see it)."""
    grid = "orca-bias:bias=0.2|0.4;straight"  # 6 cells
    argv = ["bench", "--scenarios", "swap-2,swap-3", "--planners", grid, "--seeds", "0", "--out", str(tmp_path),
            "--executor", "ray", "--workers", "2"]  # fmt: skip
    tag = uuid.uuid4().hex  # every process of the CLI's own Ray instance inherits it
    env = dict(os.environ, SIMPLAN_TEST_TAG=tag)
    cli = subprocess.Popen([sys.executable, "-m", "simplan.cli", *argv], env=env,
                           stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)  # fmt: skip
    cells = tmp_path / "cells"
    deadline = time.monotonic() + 120
    while not list(cells.glob("*.json")) and cli.poll() is None and time.monotonic() < deadline:
        time.sleep(0.01)
    cli.send_signal(signal.SIGINT)
    _, err = cli.communicate(timeout=120)
    assert cli.returncode == 130 and "simplan: interrupted" in err.decode(), err.decode()[-500:]
    kept = {p.name: p.stat().st_mtime_ns for p in cells.glob("*.json")}
    assert 0 < len(kept) < 6 and all(load_cell(cells / n) is not None for n in kept)
    deadline = time.monotonic() + 30
    while processes_with_env("SIMPLAN_TEST_TAG", tag) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not processes_with_env("SIMPLAN_TEST_TAG", tag)  # tasks cancelled, the instance gone
    assert main(argv) == 0  # on this session's instance: the missing cells only
    rows = run_bench(["swap-2", "swap-3"], [v for g in grid.split(";") for v in Variant.parse_grid(g)], [0], tmp_path)
    assert len(rows) == 6 and not any(r["error"] for r in rows)
    assert all((cells / n).stat().st_mtime_ns == t for n, t in kept.items())
