"""`simplan run --plot/--video` and the picture and page in every run folder, read back from the files."""

import json
import subprocess
import sys

import imageio.v3 as iio
import numpy as np

from tests.test_cli import ENV, assert_bad_input, simplan


def test_run_without_gl_writes_picture_page_plot_and_a_matplotlib_video(tmp_path):
    args = ["run", "swap-2", "--planner", "straight", "--out", tmp_path / "run", "--plot", tmp_path / "p.png",
            "--video", tmp_path / "v.mp4"]  # fmt: skip
    r = subprocess.run([sys.executable, "-m", "simplan.cli", *map(str, args)], capture_output=True, text=True,
                       env={**ENV, "MUJOCO_GL": "disable"}, timeout=300)  # fmt: skip
    assert r.returncode == 1, r.stderr  # straight swap: head-on contact
    assert "drawing the video with matplotlib" in r.stderr  # no GL: the fallback, said once
    out = tmp_path / "run"
    assert sorted(p.name for p in out.iterdir()) == ["plan.npz", "report.html", "report.json", "run.png"]
    report = json.loads((out / "report.json").read_text())
    assert report["video"] == str(tmp_path / "v.mp4")
    folder_png, plot = iio.imread(out / "run.png"), iio.imread(tmp_path / "p.png")
    assert folder_png.shape == plot.shape and np.array_equal(folder_png, plot)  # the same picture
    frames = iio.imread(tmp_path / "v.mp4", index=None)
    assert frames.shape[0] == int(report["execution"]["sim_seconds"] * 20) + 1
    page = (out / "report.html").read_text()
    assert "data:video/mp4;base64," in page and "data:image/png;base64," in page and "FAILED" in page


def test_bad_plot_name_is_refused_before_any_work(tmp_path):
    assert_bad_input(simplan("run", "swap-2", "--planner", "straight", "--plot", tmp_path / "p.jpg"), "--plot")
    (tmp_path / "taken.png").write_text("mine")
    r = simplan("run", "swap-2", "--planner", "straight", "--plot", tmp_path / "taken.png")
    assert_bad_input(r, "refusing to overwrite")
    assert (tmp_path / "taken.png").read_text() == "mine"


def test_gl_renderer_with_rendering_turned_off_is_bad_input(tmp_path):
    args = ["run", "swap-2", "--planner", "straight", "--video", tmp_path / "v.mp4", "--video-renderer", "gl"]
    r = subprocess.run([sys.executable, "-m", "simplan.cli", *map(str, args)], capture_output=True, text=True,
                       env={**ENV, "MUJOCO_GL": "disable"}, timeout=300)  # fmt: skip
    assert_bad_input(r, "MUJOCO_GL=disable turns rendering off")


def test_bench_writes_its_page(tmp_path):
    from simplan.cli import main

    argv = ["bench", "--scenarios", "swap-2", "--planners", "straight", "--seeds", "0", "--out", str(tmp_path),
            "--workers", "1"]  # fmt: skip
    assert main(argv) == 0
    page = (tmp_path / "bench.html").read_text()
    assert page.count('src="data:image/png;base64,') == 3  # success, length, plan time vs N
    assert "swap-2" in page and "0 %" in page  # straight lines collide head-on
