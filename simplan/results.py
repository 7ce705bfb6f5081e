"""What a run returns: `Run` (report, plan, reference, execution; save, plot, animate, page, notebook
display) and `Animation` (a written animation file that a notebook shows inline)."""

from __future__ import annotations

import numbers
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from simplan.errors import UserError
from simplan.limits import short
from simplan.plan import Plan
from simplan.scenario import Scenario

if TYPE_CHECKING:  # matplotlib loads only when a figure is drawn
    from matplotlib.figure import Figure

    from simplan.execution import Execution
    from simplan.timing import Reference

DPI_MAX = 600  # the run picture at 600 dpi is ~8400 × 5400 px (~180 MB of RGBA while drawn)
FIGURE_NAME = "run.png"
PAGE_NAME = "report.html"


def _publish(final: Path, write) -> Path:
    """`write(tmp)` to a temporary name beside `final`, then move it into place without ever replacing
    a file (simplan.outputs); returns where it landed."""
    from simplan.outputs import publish_file, temp_path

    tmp = temp_path(final)
    try:
        write(tmp)
        return publish_file(tmp, final)
    finally:
        if tmp.exists():
            tmp.unlink()


@dataclass(eq=False)
class Animation:
    """A written animation file; shows itself inline in a notebook (<video> for mp4, <img> for gif)."""

    path: Path
    frames: int

    def _repr_html_(self) -> str:
        """Notebook display: the animation inline."""
        from simplan.run_page import video_html

        return video_html(self.path)


@dataclass(eq=False)
class Run:
    """One run's typed values and its report (the dict written as report.json).

    plan/reference: the plan that was executed and its timing (closed loop: the first plan and its
    reference). execution: `simplan.sim.Execution` with the executed tracks, contacts and distances.
    """

    scenario: Scenario
    plan: Plan
    reference: Reference | None
    execution: Execution
    report: dict = field(repr=False)

    @property
    def success(self) -> bool:
        """No contact of either kind and every (working) robot at its goal."""
        return bool(self.report["success"])

    @property
    def closed_loop(self) -> bool:
        """Whether the run replanned from the simulated state (`run(..., closed_loop=True)`)."""
        return self.report.get("mode") == "closed-loop"

    def figure(self) -> Figure:
        """The run picture as a matplotlib Figure (map, paths, closest approach, contacts, timelines)."""
        from simplan.plots import run_figure

        return run_figure(self.scenario, self.plan, self.execution)

    def plot(self, path: str | Path, *, dpi: int = 90) -> Path:
        """Write the run picture (.png, .svg or .pdf); never overwrites a file."""
        from simplan.plan import safe_output_path
        from simplan.plots import save_figure

        path = safe_output_path(path)
        if path.suffix.lower() not in (".png", ".svg", ".pdf"):
            raise UserError(f"plot {path}: use a .png, .svg or .pdf file name")
        if isinstance(dpi, bool) or not isinstance(dpi, numbers.Real) or not 10 <= dpi <= DPI_MAX:
            # dpi 100,000 was std::bad_alloc from matplotlib; 0 and NaN were ValueErrors
            raise UserError(f"plot dpi {short(dpi)}: use 10 to {DPI_MAX}")
        return _publish(path, lambda tmp: save_figure(self.figure(), tmp, dpi=dpi))

    def animate(self, path: str | Path | None = None, *, fps: float = 20.0, size_px: int = 480,
                progress: bool = False) -> Animation:  # fmt: skip
        """A GL-free animation of the execution (matplotlib → .mp4 or .gif); default path: a temporary
        .mp4. Returns an Animation, which a notebook shows inline."""
        from simplan.animation import MatplotlibAnimator
        from simplan.plan import safe_output_path

        if path is None:
            import tempfile

            from simplan.outputs import slug

            # the name is data, never a path: '../x' or 'a/b' must not pick the folder
            path = Path(tempfile.mkdtemp(prefix="simplan-")) / f"{slug(self.scenario.name)}.mp4"
        path = safe_output_path(path)
        if path.suffix.lower() not in (".mp4", ".gif"):  # here: the animator would name the temporary file
            raise UserError(f"animation {short(path)}: use a .mp4 or .gif file name")
        animator = MatplotlibAnimator(self.scenario, self.execution, size_px=size_px, plan=self.plan)
        frames = []
        path = _publish(path, lambda tmp: frames.append(animator.write(tmp, fps=fps, progress=progress)))
        return Animation(path, frames[0])

    def page(self, path: str | Path) -> Path:
        """Write the self-contained HTML page of this run (video if any, picture, numbers)."""
        from simplan.plan import safe_output_path
        from simplan.run_page import write_run_page

        path = safe_output_path(path)
        if path.suffix.lower() not in (".html", ".htm"):  # page("p.png") wrote HTML under a picture's name
            raise UserError(f"page {short(path)}: use a .html file name")
        png = self._png()
        return _publish(path, lambda tmp: write_run_page(tmp, self.report, png, self.report.get("video")))

    def save(self, folder: str | Path, *, picture: bool = True, page: bool = True, if_taken: str = "refuse") -> Path:
        """Write the run folder exactly as the CLI does: report.json, plan.npz, run.png (picture) and
        report.html (page). A folder that already holds files is never overwritten: refused
        (`if_taken="refuse"`), or — for a folder checked before the run that gained files during it —
        the results go to a fresh sibling (`"sibling"`, said on stderr). Returns the folder written."""
        from simplan import pipeline
        from simplan.limits import check_path
        from simplan.outputs import fresh_out_dir
        from simplan.run_page import write_run_page

        if if_taken not in ("refuse", "sibling"):
            raise UserError(f"save: if_taken must be 'refuse' or 'sibling', got {short(if_taken)}")
        folder = check_path(folder, "save")  # str(None) was the folder 'None'
        out = folder if if_taken == "sibling" else fresh_out_dir(str(folder), "")
        png = self._png() if picture or page else None

        def extra(tmp: Path) -> None:
            if picture:
                (tmp / FIGURE_NAME).write_bytes(png)
            if page:
                write_run_page(tmp / PAGE_NAME, self.report, png, self.report.get("video"))

        return pipeline.write_outputs(out, self.report, self.plan, extra)

    def summary(self) -> list[tuple[str, str]]:
        """(label, value) rows: verdict, contacts, goals, distances, times."""
        from simplan.run_page import summary_rows

        return summary_rows(self.report)

    def _png(self) -> bytes:
        import io

        buf = io.BytesIO()
        fig = self.figure()
        fig.savefig(buf, format="png", dpi=90)
        fig.clear()
        return buf.getvalue()

    def _repr_html_(self) -> str:
        """Notebook display: the summary table and the run picture."""
        from simplan.run_page import data_uri, summary_table

        img = f'<img style="max-width:100%" src="{data_uri(self._png(), "image/png")}">'
        return f"<div>{summary_table(self.report)}{img}</div>"

    def __repr__(self) -> str:
        r = self.report
        verdict = "SUCCESS" if r.get("success") else "FAILED"
        return f"<simplan.Run {r.get('scenario')} · {r.get('planner')} · seed {r.get('seed')}: {verdict}>"
