"""docs/quickstart.ipynb executed top to bottom in a real Jupyter kernel, as a reader would run it."""

import os
from pathlib import Path

import pytest

nbformat = pytest.importorskip("nbformat", reason="the test extra installs nbformat/nbclient/ipykernel")
nbclient = pytest.importorskip("nbclient", reason="the test extra installs nbformat/nbclient/ipykernel")

ROOT = Path(__file__).resolve().parents[1]


def outputs(cell, mime):
    return [o["data"][mime] for o in cell.get("outputs", []) if mime in o.get("data", {})]


def test_quickstart_runs_top_to_bottom(tmp_path, monkeypatch):
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")])))
    nb = nbformat.read(ROOT / "docs" / "quickstart.ipynb", as_version=4)
    client = nbclient.NotebookClient(nb, timeout=300, kernel_name="python3",
                                     resources={"metadata": {"path": str(tmp_path)}})  # fmt: skip
    client.execute()  # raises CellExecutionError, with the cell's traceback, if any cell fails
    code = [c for c in nb.cells if c.cell_type == "code"]
    run_cell = next(c for c in code if c.source.strip().endswith("\nrun"))
    assert any("<table" in h and "data:image/png;base64," in h for h in outputs(run_cell, "text/html"))
    assert outputs(run_cell, "application/vnd.jupyter.widget-view+json"), "no tqdm notebook widget"
    figure_cell = next(c for c in code if "bump.figure()" in c.source)
    assert outputs(figure_cell, "image/png"), "the matplotlib figure did not display"
    anim_cell = next(c for c in code if ".animate(" in c.source)
    assert any("data:image/gif;base64," in h for h in outputs(anim_cell, "text/html"))
    text = "".join(o.get("text", "") for c in code for o in c.get("outputs", []) if o.get("name") == "stdout")
    assert "UserError: planner 'straight'" in text
    assert "Traceback" not in text
