"""The README's Python example, run as written (diffusion swap-8 with a video: slow, run with -m slow)."""

import re
import subprocess
import sys
from pathlib import Path

import imageio.v3 as iio
import pytest

ROOT = Path(__file__).resolve().parents[1]


def readme_python() -> str:
    blocks = re.findall(r"```python\n(.*?)```", (ROOT / "README.md").read_text(), flags=re.S)
    assert blocks, "README has no python example"
    return blocks[0]


def test_readme_example_is_five_lines():
    assert len([line for line in readme_python().splitlines() if line.strip()]) == 5


@pytest.mark.slow
def test_readme_example_runs(tmp_path):
    r = subprocess.run([sys.executable, "-c", readme_python()], cwd=tmp_path, capture_output=True, text=True,
                       timeout=900)  # fmt: skip
    assert r.returncode == 0, r.stderr[-3000:]
    assert r.stdout.split()[0] == "True"  # the diffusion plan executes contact-free
    assert sorted(p.name for p in (tmp_path / "runs" / "swap-8").iterdir()) == [
        "plan.npz", "report.html", "report.json", "run.png"]  # fmt: skip
    assert iio.imread(tmp_path / "swap-8.mp4", index=None).shape[0] > 100
    assert iio.imread(tmp_path / "swap-8.png").std() > 10
