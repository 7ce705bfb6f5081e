"""Executors without Ray: option grids, a local pool surviving killed workers, Ctrl-C on the driver."""

import json
import os
import platform
import signal
import subprocess
import sys
import threading
import time

import pytest

from simplan.bench import Variant, cell_key, load_cell, run_bench, run_cell, without_wall_times
from simplan.errors import UserError
from simplan.executors import LocalExecutor, _check_reachable, make_executor
from simplan.loaders import load_scenario
from tests.worker_killer import WorkerKiller, pool_worker, processes


def test_option_grid_is_the_labelled_cartesian_product():
    grid = Variant.parse_grid("diffusion:steps=25|50,preset=fast|default,prior=uniform-sparse:6")
    assert [v.name for v in grid] == [
        "diffusion[preset=fast,prior=uniform-sparse:6,steps=25]",
        "diffusion[preset=default,prior=uniform-sparse:6,steps=25]",
        "diffusion[preset=fast,prior=uniform-sparse:6,steps=50]",
        "diffusion[preset=default,prior=uniform-sparse:6,steps=50]",
    ]
    assert grid[2].options == {"steps": 50, "preset": "fast", "prior": "uniform-sparse:6"}
    labelled = Variant.parse_grid("abl=orca-bias:bias=0.2|0.4")
    assert [v.name for v in labelled] == ["abl[bias=0.2]", "abl[bias=0.4]"]
    assert labelled[0].options == {"bias": "0.2"}
    assert Variant.parse_grid("straight") == [Variant("straight")]
    with pytest.raises(UserError, match="empty value"):
        Variant.parse_grid("orca:bias=0.2|")


def test_variants_sharing_a_cell_file_are_refused(tmp_path):
    with pytest.raises(UserError, match="same cell file name"):
        run_bench(["swap-2"], [Variant("straight"), Variant("straight")], [0], tmp_path, progress=False)


def test_executor_choice_errors_are_one_line():
    with pytest.raises(UserError, match="--address needs --executor ray"):
        make_executor("local", None, "auto")
    with pytest.raises(UserError, match="--workers must be"):
        make_executor("local", 0, None)


def test_ray_errors_are_one_line(monkeypatch):
    with pytest.raises(UserError, match="no Ray cluster answers"):
        _check_reachable("127.0.0.1:1", timeout_s=2)
    with pytest.raises(UserError, match="expected HOST:PORT"):
        _check_reachable("nonsense")
    monkeypatch.setitem(sys.modules, "ray", None)  # as in the default install, without the extra
    with pytest.raises(UserError, match=r"needs Ray: pip install 'simplan\[ray\]'"):
        make_executor("ray", None, None)


def _reference(scenario: str, variant: Variant, seed: int) -> dict:
    """The cell computed here, in this process: what every worker must reproduce."""
    rep = run_cell(load_scenario(scenario), scenario, variant, seed, 60.0)
    return without_wall_times(json.loads(json.dumps(rep, default=float)))


def test_local_pool_reruns_or_records_cells_of_killed_workers(tmp_path):
    straight, cells = Variant("straight"), [("swap-2", 0), ("swap-2", 1), ("swap-4", 0)]
    # one attempt only: the cells in flight when a worker dies are recorded failed (and `lost`) ...
    with WorkerKiller(pool_worker) as killer, LocalExecutor(2, max_attempts=1) as ex:
        rows = run_bench(["swap-2", "swap-4"], [straight], [0, 1], tmp_path, progress=False, executor=ex)
    assert killer.killed
    lost = [r for r in rows if r["error"]]
    assert lost and all("worker process died" in r["error"] and r["success"] is False for r in lost)
    # ... and a rerun runs them again, with retries: another killed worker costs nothing
    with WorkerKiller(pool_worker) as killer, LocalExecutor(2, max_attempts=3) as ex:
        rows = run_bench(["swap-2", "swap-4"], [straight], [0, 1], tmp_path, progress=False, executor=ex)
    assert killer.killed and not any(r["error"] for r in rows)
    for scenario, seed in cells:
        rep = load_cell(tmp_path / "cells" / f"{cell_key(scenario, straight, seed)}.json")
        assert rep["machine"] == {
            "host": platform.node(),
            "cpu": rep["machine"]["cpu"],
            "cores": os.cpu_count(),
        }
        assert without_wall_times(rep) == _reference(scenario, straight, seed)
    assert not list((tmp_path / "cells").glob("*.part"))


def test_ctrl_c_leaves_only_complete_cells_and_a_rerun_finishes(tmp_path):
    """SIGINT to the driver mid-bench (a terminal's Ctrl-C also reaches the workers, which ignore it)."""
    args = (
        ["swap-2", "swap-3"],
        Variant.parse_grid("orca-bias:bias=0.2|0.4") + [Variant("straight")],
        [0, 1],
    )
    cells = tmp_path / "cells"

    def interrupt_after_first_cell():
        while not list(cells.glob("*.json")):
            time.sleep(0.01)
        os.kill(os.getpid(), signal.SIGINT)

    threading.Thread(target=interrupt_after_first_cell, daemon=True).start()
    with pytest.raises(KeyboardInterrupt):
        run_bench(*args, tmp_path, workers=2, progress=False)
    deadline = time.monotonic() + 30  # a loaded machine may take a moment to end a worker
    while [p for p in processes() if pool_worker(*p)] and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not [p for p in processes() if pool_worker(*p)]  # the pool's workers are gone
    kept = {p.name: p.stat().st_mtime_ns for p in cells.glob("*.json")}
    assert 0 < len(kept) < 12  # 2 scenarios × 3 variants × 2 seeds
    assert all(load_cell(cells / name) is not None for name in kept)
    rows = run_bench(*args, tmp_path, workers=2, progress=False)
    assert len(rows) == len(list(cells.glob("*.json"))) == 12 and not any(r["error"] for r in rows)
    assert all((cells / n).stat().st_mtime_ns == t for n, t in kept.items())  # finished cells kept


def test_the_default_install_never_imports_ray():
    code = (
        "import sys, simplan.cli, simplan.bench, simplan.executors, planners.data.commands\n"
        "simplan.executors.make_executor('local').close()\n"
        "assert 'ray' not in sys.modules, 'ray imported'\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True, timeout=120)
