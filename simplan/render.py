"""Off-screen rendering of a Simulation: top-down frames with goals, fading trails and contact flashes.

MuJoCo picks its GL backend from MUJOCO_GL when `mujoco` is first imported, so `select_gl_backend()`
must run before anything imports mujoco (the CLI calls it first). This module imports mujoco only
inside VideoRecorder. Headless runs (no video) need no GL at all.
"""

from __future__ import annotations

import os
import subprocess
import sys
from collections import deque
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from simplan.errors import UserError
from simplan.scene import robot_colors

_BACKENDS = ("egl", "osmesa")
_PROBE = (
    "import mujoco\n"
    "m = mujoco.MjModel.from_xml_string('<mujoco><worldbody><geom size=\".1\"/></worldbody></mujoco>')\n"
    "r = mujoco.Renderer(m, 8, 8)\n"
    "r.update_scene(mujoco.MjData(m))\n"
    "r.render()\n"
    "r.close()\n"
)
INSTALL_HINT = (
    "no off-screen OpenGL backend works (tried MUJOCO_GL=egl, osmesa); install one, e.g. "
    "`apt-get install libegl1 libgl1-mesa-dri` (EGL) or `apt-get install libosmesa6` (OSMesa), "
    "or run without --video"
)


def _probe(backend: str, timeout: float = 60.0) -> bool:
    """Render 8×8 pixels in a fresh process (a failing GL library can abort a process), in the environment
    this process will render in: a PYOPENGL_PLATFORM the user set stays (the probe used to replace it, so
    PYOPENGL_PLATFORM=osmesa passed the EGL probe, then failed the run's first frame, after planning)."""
    env = dict(os.environ, MUJOCO_GL=backend)
    env.setdefault("PYOPENGL_PLATFORM", backend)
    try:
        res = subprocess.run([sys.executable, "-c", _PROBE], env=env, capture_output=True, timeout=timeout)
    except (OSError, subprocess.TimeoutExpired):
        return False
    return res.returncode == 0


def gl_works(backend: str) -> bool:
    """Whether MuJoCo renders with MUJOCO_GL=`backend` in this environment (probed in a fresh process)."""
    return _probe(backend)


_VALID_GL = ("egl", "osmesa", "glx", "glfw", "enable", "enabled", "on", "true", "1")
_NO_GL = ("disable", "disabled", "off", "false", "0")


def check_gl_env() -> str:
    """MUJOCO_GL as mujoco will read it ('' if unset); a value mujoco would refuse at import is bad
    input (one line), not a traceback from deep inside the first command that simulates."""
    chosen = os.environ.get("MUJOCO_GL", "").strip().lower()
    if chosen and chosen not in _VALID_GL + _NO_GL:
        raise UserError(
            f"MUJOCO_GL={chosen[:40]!r} is not a MuJoCo GL backend (egl, osmesa, glfw, or disable); "
            "fix or unset it"
        )
    return chosen


def select_gl_backend(required: bool = True) -> str | None:
    """Choose MUJOCO_GL (EGL, else OSMesa), set it in os.environ and return its name.

    A MUJOCO_GL the user already set is respected (returned as is). With no working backend:
    UserError with install instructions if `required`, else None (headless runs still work).
    Must be called before `mujoco` is imported anywhere in the process.
    """
    chosen = check_gl_env()
    platform = os.environ.get("PYOPENGL_PLATFORM", "").strip()
    if chosen:
        if required and not _probe(chosen):  # say what was really tried: the user's choice only
            also = f" with PYOPENGL_PLATFORM={platform[:20]}" if platform and platform != chosen else ""
            raise UserError(
                f"MUJOCO_GL={chosen} is set but cannot render here{also}; unset {'them' if also else 'it'} to let simplan try "
                f"{' then '.join(_BACKENDS)}, or run without --video"
            )
        return chosen
    for backend in sorted(_BACKENDS, key=lambda b: b != platform):  # the user's PYOPENGL_PLATFORM first
        if _probe(backend):
            if "mujoco" in sys.modules:  # too late: mujoco read MUJOCO_GL when it was imported
                raise RuntimeError("select_gl_backend() must run before anything imports mujoco")
            os.environ["MUJOCO_GL"] = backend
            os.environ.setdefault("PYOPENGL_PLATFORM", backend)
            return backend
    if required:
        raise UserError(INSTALL_HINT)
    return None


@contextmanager
def recording(video):
    """The one place a recorder is opened and closed: yields an on_frame callback for
    Simulation.run_until / sim.execute. video: None (yields None), a path (a VideoRecorder, closed on
    exit, also on error), or a callable the caller owns (yielded as is, not closed)."""
    if video is None or callable(video):
        yield video
        return
    recorder = VideoRecorder(video)
    try:
        yield recorder
    finally:
        recorder.close()


class VideoRecorder:
    """on_frame callback for Simulation.run_until: renders at `fps` of sim time, streams to a file.

    .mp4 (H.264 via imageio-ffmpeg) or .gif. Robots keep their scene colours; trails of the last
    `trail_s` seconds fade out; a contact flashes a red marker for `flash_s` after it starts (and
    while it lasts). Shadows are off unless asked (~4x cheaper on software GL).
    """

    def __init__(
        self,
        path: str | Path,
        width: int = 640,
        height: int = 480,
        fps: float = 30.0,
        shadows: bool = False,
        trail_s: float = 3.0,
        flash_s: float = 0.3,
        camera: str = "top",
    ):
        self.path = Path(path)
        if self.path.suffix.lower() not in (".mp4", ".gif"):
            raise UserError(f"video {self.path}: expected a .mp4 or .gif path")
        if not self.path.parent.is_dir():
            raise UserError(f"video {self.path}: folder {self.path.parent} does not exist")
        self.width, self.height, self.fps = int(width), int(height), float(fps)
        self.shadows, self.trail_s, self.flash_s, self.camera = shadows, trail_s, flash_s, camera
        self.frames = 0
        self._renderer = self._writer = None
        self._trail: deque | None = None

    # ------------------------------------------------------------ lifecycle

    def _open(self, sim) -> None:
        import imageio.v2 as imageio
        import mujoco

        self._mj = mujoco
        # Trail: one point every 3 frames (10 Hz) is smooth enough and keeps the geom count low.
        self._trail_every = 3
        self._trail = deque(maxlen=max(2, int(self.trail_s * self.fps / self._trail_every)))
        # The physics model has no visuals (faster): draw a twin that has them, posed from sim's qpos.
        self._model = sim.visual_model()
        self._data = mujoco.MjData(self._model)
        max_geom = self._model.ngeom + sim.n * (self._trail.maxlen + 4) + 64
        try:
            self._renderer = mujoco.Renderer(self._model, self.height, self.width, max_geom=max_geom)
        except Exception as e:  # noqa: BLE001 - GL errors come in many types
            user = os.environ.get("MUJOCO_GL") if os.environ.get("MUJOCO_GL") not in _BACKENDS else None
            hint = f"MUJOCO_GL={user[:20]} was set in the environment; unset it" if user else INSTALL_HINT
            msg = str(e).splitlines()[0][:200] if str(e) else ""
            raise UserError(f"cannot render video ({type(e).__name__}: {msg}); {hint}") from None
        self._renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = bool(self.shadows)
        self._colors = robot_colors(sim.n)
        if self.path.suffix.lower() == ".gif":
            self._writer = imageio.get_writer(self.path, mode="I", duration=1000.0 / self.fps, loop=0)
        else:
            self._writer = imageio.get_writer(
                self.path, fps=self.fps, codec="libx264", pixelformat="yuv420p", quality=7, macro_block_size=8
            )
        self._eye = np.eye(3).reshape(-1)

    def close(self) -> None:
        """Finish the file and free the GL context explicitly (OSMesa raises at interpreter exit)."""
        if self._writer is not None:
            self._writer.close()
            self._writer = None
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    # ------------------------------------------------------------ frames

    def __call__(self, sim) -> None:
        if self._renderer is None:
            self._open(sim)
        if self.frames % self._trail_every == 0:
            self._trail.append(sim.positions())
        r = self._renderer
        self._data.qpos[:] = sim.data.qpos
        self._mj.mj_kinematics(self._model, self._data)
        self._mj.mj_camlight(self._model, self._data)  # camera and light poses are not kinematics
        r.update_scene(self._data, camera=self.camera)
        self._draw_trails(r.scene, sim.positions())
        self._draw_contacts(r.scene, sim)
        self._writer.append_data(r.render())
        self.frames += 1

    def _add(self, scene, kind, size, pos, rgba) -> None:
        if scene.ngeom >= scene.maxgeom:
            return
        g = scene.geoms[scene.ngeom]
        self._mj.mjv_initGeom(g, kind, np.asarray(size, float), np.asarray(pos, float), self._eye, rgba)
        scene.ngeom += 1

    def _draw_trails(self, scene, now: np.ndarray) -> None:
        pts = list(self._trail) + [now]
        if len(pts) < 2:
            return
        mj, z = self._mj, 0.006
        k = len(pts) - 1
        for s in range(k):
            alpha = 0.85 * (s + 1) / k  # older → fainter
            for i, color in enumerate(self._colors):
                a, b = pts[s][i], pts[s + 1][i]
                if (a[0] - b[0]) ** 2 + (a[1] - b[1]) ** 2 < 1e-8 or scene.ngeom >= scene.maxgeom:
                    continue
                g = scene.geoms[scene.ngeom]
                mj.mjv_initGeom(g, mj.mjtGeom.mjGEOM_LINE, np.zeros(3), np.zeros(3), self._eye, np.zeros(4))
                mj.mjv_connector(g, mj.mjtGeom.mjGEOM_LINE, 4.0, np.r_[a, z], np.r_[b, z])
                g.rgba[:] = (*color, alpha)
                scene.ngeom += 1

    def _draw_contacts(self, scene, sim) -> None:
        t = sim.time
        shown = {id(c): c for c in sim.active_contacts()}
        for c in reversed(sim.contacts):  # episodes are in start order
            if t - c.time_s > self.flash_s:
                break
            shown[id(c)] = c
        for c in shown.values():
            pulse = 0.5 + 0.5 * np.cos(2 * np.pi * 4.0 * (t - c.time_s))  # blinks at 4 Hz
            rgba = np.array([1.0, 0.05, 0.05, 0.35 + 0.6 * pulse], np.float32)
            z = 2 * sim.scenario.robot_radius + 0.2  # above robots and obstacles
            self._add(scene, self._mj.mjtGeom.mjGEOM_SPHERE, (0.18, 0, 0), (*c.position, z), rgba)
