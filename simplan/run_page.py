"""Self-contained HTML pages: one per run (video or animation, the run picture, the report's numbers)
and one per bench (the results table and its plots).

Everything is inlined (images and video as data: URIs, CSS in the page), so a page can be mailed or
attached as one file. Every string that came from a file or a planner is HTML-escaped: it is data.
A small inline script marks `data-figures`/`data-video` on <body> once they have loaded and collects
script errors in `data-errors`, so a headless browser can check the page (tests/test_run_page.py).
"""

from __future__ import annotations

import base64
import html
import json
from pathlib import Path

MAX_EMBED_BYTES = 40 * 2**20  # larger videos are named, not inlined (a page stays openable)

_STYLE = """
body{font-family:system-ui,sans-serif;margin:1.5em auto;max-width:1150px;color:#222;padding:0 1em}
h1{font-size:1.3em} h2{font-size:1.05em;margin-top:1.6em}
table{border-collapse:collapse;font-size:0.9em} td,th{border:1px solid #ccc;padding:3px 8px;text-align:left}
th{background:#f3f3f3} .ok{color:#1a7f37;font-weight:bold} .bad{color:#c62828;font-weight:bold}
img.figure{max-width:100%;border:1px solid #ddd} video,img.anim{max-width:100%;border:1px solid #ddd}
pre{background:#f7f7f7;padding:0.8em;overflow:auto;font-size:0.8em;max-height:30em}
"""

_CHECKS = """
<script>
document.body.dataset.errors = "";
window.addEventListener("error", e => { document.body.dataset.errors += (e.message || "load error") + ";"; }, true);
function simplanMark() {
  const figs = Array.from(document.querySelectorAll("img.figure, img.anim"));
  if (figs.every(i => i.complete && i.naturalWidth > 0)) document.body.dataset.figures = String(figs.length);
}
document.querySelectorAll("img").forEach(i => i.addEventListener("load", simplanMark));
simplanMark();
const v = document.querySelector("video");
if (v) {
  const ok = () => { document.body.dataset.video = v.videoWidth + "x" + v.videoHeight; };
  if (v.readyState >= 1) ok(); else v.addEventListener("loadedmetadata", ok);
  v.addEventListener("error", () => { document.body.dataset.errors += "video;"; });
}
</script>
"""


def _e(x) -> str:
    return html.escape(str(x), quote=True)


def data_uri(data: bytes, mime: str) -> str:
    return f"data:{mime};base64,{base64.b64encode(data).decode('ascii')}"


def _num(x, fmt: str = "{:.3f}", unit: str = "") -> str:
    if x is None:
        return "–"
    return fmt.format(x) + unit


def summary_rows(report: dict) -> list[tuple[str, str]]:
    """(label, value) pairs of a run report for a summary table; values are plain text."""
    ex, pl, tm = report.get("execution", {}), report.get("plan") or {}, report.get("timing") or {}
    reached = ex.get("reached", [])
    rows = [
        ("scenario", report.get("scenario")),
        ("planner", report.get("planner")),
        ("seed", report.get("seed")),
        ("mode", report.get("mode", "open loop")),
        ("result", "SUCCESS" if report.get("success") else "FAILED"),
        ("robots", report.get("robots")),
        ("goals reached", f"{sum(bool(r) for r in reached)}/{len(reached)}"),
        ("robot–robot contacts", ex.get("robot_robot_contacts")),
        ("robot–obstacle contacts", ex.get("robot_obstacle_contacts")),
        ("planned min centre distance", _num(pl.get("min_robot_distance_m"), unit=" m")),
        ("executed min centre distance", _num(ex.get("min_robot_distance_m"), unit=" m")),
        ("max tracking error", _num(ex.get("max_tracking_error_m"), unit=" m")),
        ("mean path length", _num((pl.get("length_m") or {}).get("mean"), "{:.2f}", " m")),
        ("plan wall time", _num(pl.get("wall_seconds"), "{:.2f}", " s")),
        ("timed duration", _num(tm.get("duration_s"), "{:.2f}", " s")),
        ("simulated", _num(ex.get("sim_seconds"), "{:.2f}", " s")),
    ]
    cl = report.get("closed_loop")
    if cl:
        rows.append(("replans", cl.get("replans")))
        rows.append(("ended", cl.get("ended")))
    sf = ex.get("safety_filter")
    if sf:
        rows.append(("safety-filter interventions", sf.get("total_interventions")))
    return [(label, "–" if value is None else str(value)) for label, value in rows]


def summary_table(report: dict) -> str:
    """The summary as an HTML table (escaped)."""
    cells = []
    for label, value in summary_rows(report):
        cls = ' class="ok"' if value == "SUCCESS" else ' class="bad"' if value == "FAILED" else ""
        cells.append(f"<tr><th>{_e(label)}</th><td{cls}>{_e(value)}</td></tr>")
    return '<table class="simplan-summary">' + "".join(cells) + "</table>"


def video_html(path: str | Path | None) -> str:
    """A <video> (mp4) or <img> (gif) with the file inlined; a note when missing or too large."""
    if path is None:
        return ""
    path = Path(path)
    if not path.is_file():
        return f"<p>video {_e(path.name)} not found</p>"
    size = path.stat().st_size
    if size > MAX_EMBED_BYTES:
        return f"<p>video {_e(path.name)} ({size / 2**20:.0f} MB) is too large to inline; open it beside this page</p>"
    if path.suffix.lower() == ".gif":
        return f'<img class="anim" alt="animation" src="{data_uri(path.read_bytes(), "image/gif")}">'
    src = data_uri(path.read_bytes(), "video/mp4")
    return f'<video controls loop muted playsinline preload="auto" src="{src}"></video>'


def run_page(report: dict, figure_png: bytes | None = None, video: str | Path | None = None) -> str:
    """The whole page of one run as a string."""
    title = f"simplan · {report.get('scenario')} · {report.get('planner')} · seed {report.get('seed')}"
    parts = [f"<h1>{_e(title)}</h1>", summary_table(report)]
    if video is not None:
        parts += ["<h2>Execution</h2>", video_html(video)]
    if figure_png is not None:
        parts += [
            "<h2>Paths, closest approach, contacts, distance and tracking error</h2>",
            f'<img class="figure" alt="run figure" src="{data_uri(figure_png, "image/png")}">',
        ]
    contacts = (report.get("execution") or {}).get("contacts") or []
    if contacts:
        rows = "".join(
            f"<tr><td>{k + 1}</td><td>{_e(c.get('time_s'))}</td><td>{_e(c.get('a'))}</td>"
            f"<td>{_e(c.get('b'))}</td><td>{_e(c.get('depth_m'))}</td></tr>"
            for k, c in enumerate(contacts)
        )
        parts += ["<h2>Contacts</h2><table><tr><th>#</th><th>time (s)</th><th>a</th><th>b</th>"
                  f"<th>depth (m)</th></tr>{rows}</table>"]  # fmt: skip
    parts += ["<h2>report.json</h2>", f"<details><pre>{_e(json.dumps(report, indent=2, default=str))}</pre></details>"]
    return _page(title, "\n".join(parts))


def _page(title: str, body: str) -> str:
    return (
        f'<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8"><title>{_e(title)}</title>'
        f"<style>{_STYLE}</style></head>\n<body>\n{body}\n{_CHECKS}</body></html>\n"
    )


def write_run_page(path: str | Path, report: dict, figure_png: bytes | None, video=None) -> Path:
    path = Path(path)
    path.write_text(run_page(report, figure_png, video), encoding="utf-8")
    return path


# ---------------------------------------------------------------- bench


def bench_page(aggregated: list[dict], plots: list[Path], title: str = "simplan bench") -> str:
    """A bench's page: one table row per (scenario, planner) of `simplan.bench.aggregate`, and its plots."""
    cols = ("scenario", "planner", "seeds", "errors", "success_rate", "contacts", "planned_min_dist_m",
            "executed_min_dist_m", "length_mean_m", "makespan_s", "plan_wall_s")  # fmt: skip
    head = "".join(f"<th>{_e(c)}</th>" for c in cols)
    body = ["<tr>" + "".join(f"<td>{_e(_cell(a.get(c), c))}</td>" for c in cols) + "</tr>" for a in aggregated]
    parts = [f"<h1>{_e(title)}</h1>", f"<table><tr>{head}</tr>{''.join(body)}</table>"]
    for p in plots:
        parts.append(f'<h2>{_e(Path(p).stem)}</h2><img class="figure" alt="{_e(Path(p).stem)}" '
                     f'src="{data_uri(Path(p).read_bytes(), "image/png")}">')  # fmt: skip
    return _page(title, "\n".join(parts))


def write_bench_page(rows: list[dict], plots: list[Path], out_dir: Path) -> Path:
    """bench.html beside results.md: the aggregated table and the plots, self-contained."""
    from simplan.bench import aggregate

    path = Path(out_dir) / "bench.html"
    path.write_text(bench_page(aggregate(rows), plots), encoding="utf-8")
    return path


def _cell(v, col: str) -> str:
    if col == "success_rate" and isinstance(v, (int, float)):
        return f"{100 * v:.0f} %"
    if isinstance(v, (list, tuple)):  # (mean, std) over seeds
        return "–" if v[0] is None else f"{v[0]:.3g} ± {v[1]:.2g}"
    return "–" if v is None else str(v)
