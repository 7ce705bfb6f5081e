"""A GL-free animation of an execution, drawn with matplotlib from the recorded tracks.

Used when no off-screen GL works (or when asked): the same top-down view as the MuJoCo video — robots
as discs in their colours, goals, obstacles (appearing ones once they are there), fading trails, a red
flash where a contact starts — written as .mp4 (H.264 through imageio-ffmpeg) or .gif. The static
layer is drawn once; each frame only restores it and redraws the moving artists (Agg blitting), which
is what makes it fast enough (docs/api.md quotes the frame rate).
"""

from __future__ import annotations

import numbers
from pathlib import Path

import numpy as np

from simplan.errors import UserError
from simplan.limits import short
from simplan.scenario import Scenario


def frame_times(sim_seconds: float, fps: float) -> np.ndarray:
    """Sim instants of the frames: 0, 1/fps, ... up to the end of the execution (at least one frame)."""
    return np.arange(0.0, max(float(sim_seconds), 0.0) + 1e-9, 1.0 / fps)


SIZE_PX_MAX = 1920  # the GL renderer's largest frame side (mjcf/arena.xml offwidth)


class MatplotlibAnimator:
    """Renders frames (H, W, 3) uint8 of an execution at given sim times; `write` streams them to a file."""

    def __init__(self, scenario: Scenario, execution, *, size_px: int = 480, trail_s: float = 3.0,
                 flash_s: float = 0.3, plan=None):  # fmt: skip
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.collections import EllipseCollection, LineCollection
        from matplotlib.figure import Figure

        from simplan.plots import draw_map, draw_obstacles, robot_palette

        self.scenario, self.execution = scenario, execution
        self.trail_s, self.flash_s = float(trail_s), float(flash_s)
        if isinstance(size_px, bool) or not isinstance(size_px, numbers.Real) or not 64 <= size_px <= SIZE_PX_MAX:
            # 100,000 px asked matplotlib for a 40 GB canvas (std::bad_alloc); NaN was a ValueError
            raise UserError(f"animation size {short(size_px)} px: use 64 to {SIZE_PX_MAX}")
        size_px = int(size_px) // 16 * 16  # H.264 macro blocks: no resize warnings, no odd sizes
        dpi = 80
        self.fig = Figure(figsize=(size_px / dpi, size_px / dpi), dpi=dpi)
        self.canvas = FigureCanvasAgg(self.fig)
        ax = self.ax = self.fig.add_axes((0.0, 0.0, 1.0, 1.0))
        ax.set_axis_off()
        colors = robot_palette(scenario.n_robots)
        draw_map(ax, scenario, colors)
        if plan is not None and plan.n_robots == scenario.n_robots:
            ax.add_collection(LineCollection(list(plan.positions), colors=colors, linestyles="--",
                                             linewidths=0.6, alpha=0.35))  # fmt: skip
        self._appear = [(e.time, e.obstacle) for e in scenario.events if e.type == "obstacle"]
        self._appeared = 0
        self.times, self.tracks = execution.times, execution.positions
        d = 2 * scenario.robot_radius
        n = scenario.n_robots
        self._discs = EllipseCollection(np.full(n, d), np.full(n, d), np.zeros(n), units="xy",
                                        offsets=self.tracks[:, 0] if self.tracks.shape[1] else scenario.starts,
                                        offset_transform=ax.transData, facecolors=colors,
                                        edgecolors="black", linewidths=0.6, zorder=5)  # fmt: skip
        self._trail = LineCollection([], colors=colors, linewidths=1.6, alpha=0.75, zorder=4)
        self._flash = ax.scatter([], [], s=260, c="#ff1a1a", alpha=0.8, marker="o", zorder=6)
        self._clock = ax.text(0.02, 0.97, "", transform=ax.transAxes, va="top", fontsize=9, zorder=7)
        for artist in (self._discs, self._trail):
            ax.add_collection(artist)
        self._draw_obstacles = draw_obstacles
        self._background = None

    def _static(self, t: float) -> None:
        """(Re)draw the static layer once, and again whenever an obstacle appears."""
        due = sum(1 for at, _ in self._appear if at <= t)
        if self._background is not None and due == self._appeared:
            return
        for _, o in self._appear[self._appeared : due]:
            self._draw_obstacles(self.ax, [o])
        self._appeared = due
        for a in (self._discs, self._trail, self._flash, self._clock):
            a.set_visible(False)
        self.canvas.draw()
        self._background = self.canvas.copy_from_bbox(self.fig.bbox)
        for a in (self._discs, self._trail, self._flash, self._clock):
            a.set_visible(True)

    def frame(self, t: float) -> np.ndarray:
        """The picture at sim time t: (H, W, 3) uint8."""
        self._static(t)
        self.canvas.restore_region(self._background)
        k = int(np.clip(np.searchsorted(self.times, t, side="right") - 1, 0, max(len(self.times) - 1, 0)))
        if self.tracks.shape[1]:
            now = self.tracks[:, k]
            k0 = int(np.searchsorted(self.times, t - self.trail_s))
            step = max(1, (k - k0) // 60)  # ≤ 60 points per trail: smooth and cheap
            self._trail.set_segments(list(self.tracks[:, k0 : k + 1 : step]))
            self._discs.set_offsets(now)
        flashes = [c.position for c in self.execution.contacts if 0.0 <= t - c.time_s <= self.flash_s
                   or (c.time_s <= t and c.end_s is None)]  # fmt: skip
        self._flash.set_offsets(np.array(flashes).reshape(-1, 2))
        self._clock.set_text(f"t = {t:5.2f} s")
        for a in (self._trail, self._discs, self._flash, self._clock):
            self.ax.draw_artist(a)
        return np.asarray(self.canvas.buffer_rgba())[..., :3].copy()

    def write(self, path: str | Path, fps: float = 20.0, progress: bool = False) -> int:
        """Write the whole execution to .mp4 or .gif at `fps` frames per sim second; returns the frame count."""
        import imageio.v2 as imageio
        from tqdm.auto import tqdm

        path = Path(path)
        suffix = path.suffix.lower()
        if suffix not in (".mp4", ".gif"):
            raise UserError(f"animation {path}: use a .mp4 or .gif file name")
        if isinstance(fps, bool) or not isinstance(fps, numbers.Real) or not 1 <= fps <= 120:  # fps="20": TypeError
            raise UserError(f"animation fps {short(fps)}: use 1 to 120")
        if suffix == ".gif":
            writer = imageio.get_writer(path, mode="I", duration=1000.0 / fps, loop=0)
        else:
            writer = imageio.get_writer(path, fps=fps, codec="libx264", pixelformat="yuv420p", quality=6,
                                        macro_block_size=16)  # fmt: skip
        times = frame_times(self.execution.sim_seconds, fps)
        try:
            for t in tqdm(times, unit="frame", disable=not progress, leave=False):
                writer.append_data(self.frame(float(t)))
        finally:
            writer.close()
        return len(times)


def write_animation(scenario: Scenario, execution, path: str | Path, *, fps: float = 20.0,
                    size_px: int = 480, plan=None, progress: bool = False) -> Path:  # fmt: skip
    """Draw an execution with matplotlib (no GL) into an .mp4 or .gif; returns the path."""
    MatplotlibAnimator(scenario, execution, size_px=size_px, plan=plan).write(path, fps=fps, progress=progress)
    return Path(path)
