"""Pictures of a run without any GL: the map with planned paths and executed tracks, the closest approach
and every contact marked, and the robot–robot minimum-distance and tracking-error timelines.

Figures are `matplotlib.figure.Figure` objects drawn on the Agg canvas (no pyplot, no global state, no
display), so they work in scripts, headless CI and notebooks alike. Anything may be missing — no
obstacles, one robot, no execution (a plan only), a failed or aborted execution — and the figure still
draws what there is.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from simplan.geometry import Box, Circle
from simplan.plan import Plan
from simplan.scenario import Scenario

CONTACT_COLOR = "#d62728"
CLOSEST_COLOR = "#111111"


class RunFigure(Figure):
    """A Figure that shows itself as a PNG in notebooks without pyplot (no backend switch needed)."""

    def savefig(self, *args, **kwargs):
        """Figure.savefig, without matplotlib's 'Glyph … missing from font' warnings: a scenario named in
        CJK or emoji printed two lines of UserWarning on every run (the glyphs are drawn as boxes)."""
        import warnings

        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", message=r"Glyph \d+ .*missing from font", category=UserWarning)
            return super().savefig(*args, **kwargs)

    def _repr_png_(self) -> bytes:
        import io

        buf = io.BytesIO()
        self.savefig(buf, format="png", dpi=80)
        return buf.getvalue()


def robot_palette(n: int) -> np.ndarray:
    """(n, 3) RGB: the same colours the MuJoCo video gives the robots."""
    from simplan.scene import robot_colors

    return robot_colors(n)


@dataclass(frozen=True)
class ClosestApproach:
    """The smallest centre distance between two robots in a set of tracks, and where it happened."""

    distance_m: float
    pair: tuple[int, int]
    time_s: float
    index: int  # sample index into the tracks


def pair_distance_timeline(positions: np.ndarray) -> np.ndarray:
    """(K,) smallest centre distance over all robot pairs at each sample of (N, K, 2) tracks; inf for N < 2.

    Computed pair block by pair block so 32 robots × 3000 samples stays a few MB at a time."""
    n, k, _ = positions.shape
    out = np.full(k, np.inf)
    for a in range(n - 1):
        d = np.linalg.norm(positions[a + 1 :] - positions[a], axis=-1)  # (N-a-1, K)
        np.minimum(out, d.min(axis=0), out=out)
    return out


def closest_approach(positions: np.ndarray, times: np.ndarray) -> ClosestApproach | None:
    """The closest approach of any two robots in (N, K, 2) tracks sampled at `times`; None for N < 2."""
    n, k, _ = positions.shape
    if n < 2 or k == 0:
        return None
    timeline = pair_distance_timeline(positions)
    idx = int(np.argmin(timeline))
    d = np.linalg.norm(positions[:, idx, None] - positions[None, :, idx], axis=-1)
    np.fill_diagonal(d, np.inf)
    i, j = np.unravel_index(int(np.argmin(d)), d.shape)
    return ClosestApproach(float(timeline[idx]), (int(min(i, j)), int(max(i, j))), float(times[idx]), idx)


def draw_obstacles(ax, obstacles, **style) -> None:
    """Circles and rotated boxes as filled patches."""
    from matplotlib.patches import Circle as CirclePatch
    from matplotlib.patches import Rectangle

    style = {"facecolor": "#9a9a9a", "edgecolor": "#444444", "linewidth": 0.8, "zorder": 1} | style
    for o in obstacles:
        if isinstance(o, Circle):
            ax.add_patch(CirclePatch(o.center, o.radius, **style))
        elif isinstance(o, Box):
            w, h = o.size
            c, s = np.cos(o.yaw), np.sin(o.yaw)
            corner = np.asarray(o.center) - (c * w / 2 - s * h / 2, s * w / 2 + c * h / 2)
            ax.add_patch(Rectangle(corner, w, h, angle=float(np.degrees(o.yaw)), **style))


def appeared_obstacles(scenario: Scenario) -> list:
    """Obstacles that the scenario's events bring in during the run."""
    return [e.obstacle for e in scenario.events if e.type == "obstacle" and e.obstacle is not None]


def draw_map(ax, scenario: Scenario, colors: np.ndarray) -> None:
    """Obstacles (appearing ones hatched), starts (hollow circles) and goals (crosses), equal axes."""
    draw_obstacles(ax, scenario.obstacles)
    draw_obstacles(ax, appeared_obstacles(scenario), facecolor="none", hatch="///", linestyle="--")
    r = scenario.robot_radius
    from matplotlib.patches import Circle as CirclePatch

    for i, (s, g) in enumerate(zip(scenario.starts, scenario.goals)):
        ax.add_patch(CirclePatch(s, r, facecolor="none", edgecolor=colors[i], linewidth=1.0, zorder=3))
        ax.plot(*g, marker="x", color=colors[i], markersize=6, zorder=3)
    (x0, y0), (x1, y1) = scenario.bounds(margin=max(0.5, 2 * r))
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


def _lines(ax, tracks: np.ndarray, colors, **style) -> None:
    """One polyline per robot as a single LineCollection (fast for many robots and samples)."""
    from matplotlib.collections import LineCollection

    segs = [t[np.isfinite(t).all(axis=1)] for t in tracks]
    keep = [i for i, s in enumerate(segs) if len(s) > 1]
    if keep:
        ax.add_collection(LineCollection([segs[i] for i in keep], colors=colors[keep], **style))


def run_figure(
    scenario: Scenario,
    plan: Plan | None = None,
    execution=None,
    *,
    title: str | None = None,
    width_in: float = 11.0,
):
    """The picture of a run: map + paths (left), min-distance and tracking-error timelines (right).

    plan: drawn dashed (the planner's waypoints). execution: a `simplan.sim.Execution`; its tracks are
    drawn solid, its closest approach ringed and joined, every contact marked with a red X. Returns a
    matplotlib Figure (Agg canvas attached); `save_figure` writes it.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    fig = RunFigure(figsize=(width_in, width_in * 0.5))
    FigureCanvasAgg(fig)
    # fixed margins, not constrained layout: that costs a second full draw (~40 % of the figure's time)
    grid = fig.add_gridspec(2, 2, width_ratios=(1.15, 1.0), left=0.065, right=0.985, bottom=0.09, top=0.93,
                            wspace=0.2, hspace=0.1)  # fmt: skip
    ax_map = fig.add_subplot(grid[:, 0])
    ax_dist = fig.add_subplot(grid[0, 1])
    ax_err = fig.add_subplot(grid[1, 1], sharex=ax_dist)
    ax_dist.tick_params(labelbottom=False)  # shared time axis: labelled once, below
    colors = robot_palette(scenario.n_robots)
    draw_map(ax_map, scenario, colors)
    if plan is not None and plan.n_robots == scenario.n_robots:
        _lines(ax_map, plan.positions, colors, linestyles="--", linewidths=1.0, alpha=0.7, zorder=2)
    legend = [("--", "planned"), ("-", "executed")] if execution is not None else [("--", "planned")]
    contacts = list(getattr(execution, "contacts", []) or [])
    if execution is not None and execution.positions.size:
        _lines(ax_map, execution.positions, colors, linewidths=1.6, zorder=4)
        _mark_closest(ax_map, scenario, execution.positions, execution.times)
    for k, c in enumerate(contacts):
        ax_map.plot(*c.position, marker="X", color=CONTACT_COLOR, markersize=11, mec="white", zorder=6)
        ax_map.annotate(f"{k + 1}", c.position, xytext=(5, 5), textcoords="offset points",
                        color=CONTACT_COLOR, fontsize=8, zorder=6)  # fmt: skip
    _legend(ax_map, legend, bool(contacts))
    _distance_timeline(ax_dist, scenario, plan, execution, contacts)
    _tracking_timeline(ax_err, execution, colors)
    # the name is data: never matplotlib mathtext ('$\\undefined$' raised after the whole run, '$x^2$' drew math)
    fig.suptitle(title or _default_title(scenario, execution, contacts), fontsize=10, parse_math=False)
    return fig


def _default_title(scenario: Scenario, execution, contacts) -> str:
    if execution is None:
        return f"{scenario.name}: plan ({scenario.n_robots} robots)"
    reached = sum(bool(r) for r in execution.reached)
    return (
        f"{scenario.name}: {len(contacts)} contact{'s' * (len(contacts) != 1)}, "
        f"goals reached {reached}/{len(execution.reached)}, {execution.sim_seconds:.1f} s simulated"
    )


def _legend(ax, styles, with_contacts: bool) -> None:
    from matplotlib.lines import Line2D

    handles = [Line2D([], [], color="#555555", linestyle=ls, label=label) for ls, label in styles]
    handles.append(Line2D([], [], color="#555555", marker="x", linestyle="none", label="goal"))
    handles.append(Line2D([], [], color=CLOSEST_COLOR, marker="o", mfc="none", linestyle=":", label="closest"))
    if with_contacts:
        handles.append(Line2D([], [], color=CONTACT_COLOR, marker="X", linestyle="none", label="contact"))
    ax.legend(handles=handles, fontsize=7, loc="upper right", framealpha=0.8)


def _mark_closest(ax, scenario: Scenario, positions: np.ndarray, times: np.ndarray) -> None:
    from matplotlib.patches import Circle as CirclePatch

    ca = closest_approach(positions, times)
    if ca is None:
        return
    a, b = positions[ca.pair[0], ca.index], positions[ca.pair[1], ca.index]
    for p in (a, b):
        ax.add_patch(CirclePatch(p, scenario.robot_radius, facecolor="none", edgecolor=CLOSEST_COLOR,
                                 linewidth=1.2, linestyle=":", zorder=5))  # fmt: skip
    ax.plot([a[0], b[0]], [a[1], b[1]], color=CLOSEST_COLOR, linewidth=1.0, linestyle=":", zorder=5)
    ax.annotate(
        f"closest {ca.distance_m:.2f} m\nrobots {ca.pair[0]}–{ca.pair[1]} at {ca.time_s:.1f} s",
        (a + b) / 2, xytext=(8, -18), textcoords="offset points", fontsize=7, zorder=6,
        bbox={"boxstyle": "round", "fc": "white", "ec": "#999999", "alpha": 0.85},
    )  # fmt: skip


def _distance_timeline(ax, scenario: Scenario, plan, execution, contacts) -> None:
    ax.set_ylabel("min robot–robot\ncentre distance (m)", fontsize=8)
    contact_d = 2 * scenario.robot_radius
    if scenario.n_robots < 2:
        ax.text(0.5, 0.5, "one robot: no pairs", ha="center", va="center", transform=ax.transAxes)
        return
    ref = getattr(execution, "reference_positions", None)
    if execution is not None and ref is not None and np.isfinite(ref).any():
        ax.plot(execution.times, pair_distance_timeline(ref), "--", color="#7f7f7f", lw=1, label="reference")
    elif plan is not None:
        t = np.arange(plan.horizon) * plan.dt
        ax.plot(t, pair_distance_timeline(plan.positions), "--", color="#7f7f7f", lw=1, label="plan (plan clock)")
    if execution is not None and execution.positions.shape[1]:
        ax.plot(execution.times, pair_distance_timeline(execution.positions), color="#1f77b4", lw=1.3,
                label="executed")  # fmt: skip
    ax.axhline(contact_d, color=CONTACT_COLOR, lw=0.8, ls=":", label=f"contact (2r = {contact_d:.2f} m)")
    for c in contacts:
        ax.axvline(c.time_s, color=CONTACT_COLOR, lw=0.8, alpha=0.6)
    ax.set_ylim(bottom=0)
    ax.legend(fontsize=7, loc="upper right")
    ax.grid(alpha=0.3)


def _tracking_timeline(ax, execution, colors) -> None:
    ax.set_ylabel("tracking error (m)", fontsize=8)
    ax.set_xlabel("sim time (s)")
    ref = getattr(execution, "reference_positions", None)
    if execution is None or ref is None or not np.isfinite(ref).any():
        ax.text(0.5, 0.5, "no execution", ha="center", va="center", transform=ax.transAxes)
        return
    err = np.linalg.norm(execution.positions - ref, axis=-1)  # (N, K), NaN where no reference
    from matplotlib.collections import LineCollection

    t = execution.times
    segs = [np.column_stack([t, e]) for e in err]
    ax.add_collection(LineCollection(segs, colors=colors, linewidths=0.7, alpha=0.6))
    with np.errstate(all="ignore"):
        worst = np.nanmax(np.where(np.isfinite(err), err, -np.inf), axis=0)
    ax.plot(t, np.where(np.isfinite(worst), worst, np.nan), color="black", lw=1.1, label="max over robots")
    ax.set_xlim(t[0] if len(t) else 0, t[-1] if len(t) > 1 else 1)
    ax.set_ylim(0, max(float(np.nanmax(err)) * 1.1 if np.isfinite(err).any() else 0.0, 1e-3))
    ax.legend(fontsize=7, loc="upper right")
    ax.grid(alpha=0.3)


def save_figure(fig, path: str | Path, dpi: int = 90) -> Path:
    """Write a figure (PNG, SVG or PDF by the suffix) and free it."""
    path = Path(path)
    fig.savefig(path, dpi=dpi)
    fig.clear()
    return path
