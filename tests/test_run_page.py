"""The HTML run and bench pages, opened in a real headless browser (Debian chromium; .ci/run installs it)."""

import re
import shutil
import subprocess

import imageio.v3 as iio
import pytest

import simplan
from simplan.run_page import bench_page, run_page

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser") or shutil.which("google-chrome")
needs_browser = pytest.mark.skipif(
    CHROMIUM is None, reason="no chromium on PATH (apt-get install chromium; .ci/run does when root)"
)


def open_in_browser(path):
    """Load the page headless, let its scripts and media run; returns (<body> attributes, console lines)."""
    r = subprocess.run(
        [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
         "--enable-logging=stderr", "--v=0", "--virtual-time-budget=8000", "--dump-dom", path.as_uri()],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert r.returncode == 0, r.stderr[-2000:]
    body = re.search(r"<body([^>]*)>", r.stdout)
    assert body, r.stdout[:500]
    attrs = dict(re.findall(r'data-(\w+)="([^"]*)"', body.group(1)))
    console = [line for line in r.stderr.splitlines() if ":CONSOLE" in line]
    return attrs, console, r.stdout


@pytest.fixture(scope="module")
def run_with_video(tmp_path_factory):
    folder = tmp_path_factory.mktemp("page")
    lanes = simplan.make_scenario([[-2, 0], [2, 1.5]], [[2, 0], [-2, 1.5]], name="lanes")
    run = simplan.run(lanes, planner="straight", progress=False, video=folder / "v.mp4",
                      video_renderer="matplotlib")  # fmt: skip
    frames = iio.imread(folder / "v.mp4", index=None)  # the GL-free mp4 decodes back
    assert frames.shape[0] == int(run.execution.sim_seconds * 20) + 1 and frames.shape[1:3] == (480, 480)
    return run.save(folder / "run")


@needs_browser
def test_run_page_loads_with_video_figure_and_numbers(run_with_video):
    attrs, console, dom = open_in_browser(run_with_video / "report.html")
    assert console == [] and attrs["errors"] == ""
    assert attrs["video"] == "480x480"  # the browser decoded the inlined H.264
    assert attrs["figures"] == "1"
    assert "<video" in dom and "SUCCESS" in dom and "lanes" in dom


@needs_browser
def test_bench_page_loads_its_plots(tmp_path, run_with_video):
    from simplan.bench import aggregate, row_from_report

    rep = __import__("json").loads((run_with_video / "report.json").read_text())
    rows = [row_from_report(rep | {"seed": s}) for s in (0, 1)]
    page = tmp_path / "bench.html"
    page.write_text(bench_page(aggregate(rows), [run_with_video / "run.png"]))
    attrs, console, dom = open_in_browser(page)
    assert console == [] and attrs["errors"] == "" and attrs["figures"] == "1"
    assert "100 %" in dom


def test_strings_from_files_are_escaped():
    evil = "<script>alert(1)</script>"
    page = run_page({"scenario": evil, "planner": "p", "seed": 0, "execution": {"contacts": [{"a": evil}]}})
    assert evil not in page and "&lt;script&gt;alert(1)&lt;/script&gt;" in page
