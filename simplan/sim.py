"""Execute a Reference in MuJoCo: disc robots on slide joints, PD-controlled, with every contact recorded.

The scene is built from the templates in `mjcf/` and the scenario, so obstacles have exactly the
scenario's geometry. Physics runs at `physics_dt` (2 ms), control at `control_dt` (10 ms, 100 Hz).
Contacts are episodes: a pair touching over consecutive physics steps is one contact (and so is a
rebound that touches again within 0.25 s), recorded with its start time and largest penetration
depth. `Simulation` is incremental (follow a reference, run to a time, look at the state, follow
another), so a closed loop can replan from simulated state. An optional safety filter
(`safety=SafetyFilter()`, controllers/safety.py) sits between controller and actuators; off by default.
"""

from __future__ import annotations

import math
import time as _time
from dataclasses import dataclass, field
from pathlib import Path
from string import Template

import mujoco
import numpy as np

from controllers.pd import PDController
from controllers.safety import SafetyFilter
from mjcf import TEMPLATE_DIR
from simplan.events import EventRunner, physics_scenario
from simplan.geometry import Circle, ObstacleField
from simplan.scenario import Scenario

ROBOT_MASS = 10.0  # kg
MODEL_NAME = "simplan-arena"
# MuJoCo resets the state when qpos/qvel/qacc blow up and zeroes bad controls, each with a warning:
# any of these means the physics is no longer the scenario's, and the run is reported unstable.
_INSTABILITY = {
    "bad_qpos": mujoco.mjtWarning.mjWARN_BADQPOS,
    "bad_qvel": mujoco.mjtWarning.mjWARN_BADQVEL,
    "bad_qacc": mujoco.mjtWarning.mjWARN_BADQACC,
    "bad_ctrl": mujoco.mjtWarning.mjWARN_BADCTRL,
}
_WARNINGS: list[str] = []  # MuJoCo's last warning texts (bounded); never written to MUJOCO_LOG.TXT


def _keep_warning(message: str) -> None:
    del _WARNINGS[:-9]
    _WARNINGS.append(str(message)[:300])


# MuJoCo's default handler prints and appends to MUJOCO_LOG.TXT in the working directory; ours keeps the
# text for the report instead (the counters in MjData.warning say which kind and how often).
mujoco.set_mju_user_warning(_keep_warning)
ROBOT_HEIGHT = 0.2  # m, visual disc thickness
_TAB10 = [
    (0.12, 0.47, 0.71), (1.00, 0.50, 0.05), (0.17, 0.63, 0.17), (0.84, 0.15, 0.16), (0.58, 0.40, 0.74),
    (0.55, 0.34, 0.29), (0.89, 0.47, 0.76), (0.50, 0.50, 0.50), (0.74, 0.74, 0.13), (0.09, 0.75, 0.81),
]  # fmt: skip


def robot_colors(n: int) -> np.ndarray:
    """(n, 3) distinct RGB colours: tab10 up to 10 robots, golden-ratio hues beyond."""
    if n <= len(_TAB10):
        return np.array(_TAB10[:n])
    import colorsys

    return np.array([colorsys.hsv_to_rgb((i * 0.618034) % 1.0, 0.75, 0.9) for i in range(n)])


def _template(name: str) -> Template:
    return Template((Path(TEMPLATE_DIR) / name).read_text())


def _rgba(c, a=1.0) -> str:
    return f"{c[0]:.3f} {c[1]:.3f} {c[2]:.3f} {a:.3f}"


def build_mjcf(
    scenario: Scenario,
    physics_dt: float = 0.002,
    visuals: bool = True,
    aspect: float = 4 / 3,
    fovy: float = 45.0,
) -> str:
    """MJCF text of the scene: robots at the origin (qpos holds their world x, y), obstacles, goals.

    visuals=False leaves out what only the camera needs (floor, robot discs, goal marks): the same
    physics, ~30 % faster to step, since MuJoCo places every geom every step.
    """
    r, h, m = scenario.robot_radius, ROBOT_HEIGHT, ROBOT_MASS
    (x0, y0), (x1, y1) = scenario.bounds(margin=max(1.0, 2 * r))
    cx, cy, hx, hy = (x0 + x1) / 2, (y0 + y1) / 2, (x1 - x0) / 2, (y1 - y0) / 2
    # Top-down camera high enough that the bounds fit both vertically and horizontally.
    cam_z = max(hy, hx / aspect) / math.tan(math.radians(fovy) / 2)
    robot = dict(radius=r, mass=m, ixx=m * (3 * r * r + h * h) / 12, izz=m * r * r / 2)
    look = dict(radius=r, half_height=h / 2, body_z=h / 2 - r, top_z=h - r + 0.002, top_radius=0.25 * r)
    robots, actuators, goals, obstacles = [], [], [], []
    for i, (c, g) in enumerate(zip(robot_colors(scenario.n_robots), scenario.goals)):
        visual = _template("robot_visual.xml").substitute(look, i=i, rgba=_rgba(c)) if visuals else ""
        robots.append(_template("robot.xml").substitute(robot, i=i, visual=visual))
        actuators.append(_template("actuator.xml").substitute(i=i))
        goal = dict(i=i, x=g[0], y=g[1], radius=r, dot=0.2 * r, rgba=_rgba(c, 0.3), rgba_dot=_rgba(c, 0.9))
        goals.append(_template("goal.xml").substitute(goal) if visuals else "")
    for i, o in enumerate(scenario.obstacles):
        # as tall as the robot spheres (centred at z = r): every robot contact is on the side
        where = dict(i=i, x=o.center[0], y=o.center[1], half_height=r)
        if isinstance(o, Circle):
            obstacles.append(_template("obstacle_circle.xml").substitute(where, radius=o.radius))
        else:
            size = dict(hx=o.size[0] / 2, hy=o.size[1] / 2, yaw=o.yaw)
            obstacles.append(_template("obstacle_box.xml").substitute(where, **size))
    # The model name is a fixed identifier: no string from a scenario ever reaches the XML (names are data).
    scene = dict(name=MODEL_NAME, timestep=physics_dt, memory=f"{8 + scenario.n_robots // 4}M")
    scene.update(offwidth=1920, offheight=1440, zfar=4 * cam_z + 10, fovy=fovy)
    scene.update(center_x=cx, center_y=cy, light_z=cam_z, camera_z=cam_z)
    floor = dict(center_x=cx, center_y=cy, floor_hx=hx + 2, floor_hy=hy + 2)
    parts = dict(obstacles=obstacles, goals=goals, robots=robots, actuators=actuators)
    parts["floor"] = [_template("floor.xml").substitute(floor)] if visuals else []
    return _template("arena.xml").substitute(scene, **{k: "\n".join(v) for k, v in parts.items()})


def compile_model(xml: str, physics_dt: float, n_geoms: int | None = None) -> mujoco.MjModel:
    """Compile our own MJCF and check that its options are the code's (no flag disabled, our timestep)."""
    model = mujoco.MjModel.from_xml_string(xml)
    if model.opt.disableflags or model.opt.enableflags or abs(model.opt.timestep - physics_dt) > 1e-12:
        raise RuntimeError("MJCF options differ from the code's: the scene XML was tampered with")
    if n_geoms is not None and model.ngeom != n_geoms:
        raise RuntimeError(f"MJCF has {model.ngeom} geoms, expected {n_geoms}")
    return model


@dataclass
class Contact:
    """One contact episode between two bodies."""

    time_s: float
    a: str
    b: str
    depth_m: float
    position: tuple[float, float]
    end_s: float | None = None  # None while still touching

    @property
    def robot_robot(self) -> bool:
        return self.b.startswith("robot")

    def to_dict(self) -> dict:
        return {"time_s": round(self.time_s, 4), "a": self.a, "b": self.b, "depth_m": self.depth_m}


@dataclass
class Execution:
    """What really happened in physics; `to_dict()` is report.json's `execution` section."""

    contacts: list[Contact]
    min_robot_distance_m: float | None
    min_obstacle_clearance_m: float | None  # centre to obstacle surface; contact below robot_radius
    max_tracking_error_m: float
    goal_error_m: list[float]
    reached: list[bool]
    goal_tolerance: float
    sim_seconds: float
    wall_seconds: float
    physics_dt: float
    control_dt: float
    times: np.ndarray = field(repr=False)  # (K,) control instants
    positions: np.ndarray = field(repr=False)  # (N, K, 2) executed positions at those instants
    video: str | None = None
    events: list = field(default_factory=list)  # what the scenario's events did (EventRunner.log)
    safety_filter: dict | None = None  # the safety filter's config and interventions, when it was on
    physics: dict = field(default_factory=lambda: {"stable": True})  # MuJoCo instability, if any

    @property
    def robot_robot_contacts(self) -> int:
        return sum(c.robot_robot for c in self.contacts)

    @property
    def robot_obstacle_contacts(self) -> int:
        return sum(not c.robot_robot for c in self.contacts)

    @property
    def success(self) -> bool:
        return not self.contacts and all(self.reached) and self.physics["stable"]

    def to_dict(self) -> dict:
        return {
            "robot_robot_contacts": self.robot_robot_contacts,
            "robot_obstacle_contacts": self.robot_obstacle_contacts,
            "contacts": [c.to_dict() for c in self.contacts],
            "min_robot_distance_m": self.min_robot_distance_m,
            "min_obstacle_clearance_m": self.min_obstacle_clearance_m,
            "max_tracking_error_m": self.max_tracking_error_m,
            "goal_error_m": self.goal_error_m,
            "reached": self.reached,
            "goal_tolerance_m": self.goal_tolerance,
            "sim_seconds": self.sim_seconds,
            "wall_seconds": self.wall_seconds,
            "real_time_factor": self.sim_seconds / self.wall_seconds if self.wall_seconds > 0 else None,
            "physics_dt": self.physics_dt,
            "control_dt": self.control_dt,
            "physics": self.physics,
            **({"events": self.events} if self.events else {}),
            **({"safety_filter": self.safety_filter} if self.safety_filter is not None else {}),
        }


class Simulation:
    """The MuJoCo scene of a scenario, stepped incrementally under a tracking controller."""

    # A pair that separates for at most this long and touches again is one contact: after a glancing
    # bump the PD loop (ω = 10 rad/s, quarter period 0.16 s) pulls the robots back together; measured
    # re-touches come 60-120 ms later. Separate encounters are seconds apart.
    contact_merge_s = 0.25

    def __init__(
        self,
        scenario: Scenario,
        controller=None,
        physics_dt: float = 0.002,
        control_dt: float = 0.01,
        safety: SafetyFilter | None = None,
    ):
        substeps = round(control_dt / physics_dt)
        if physics_dt <= 0 or substeps < 1 or abs(substeps * physics_dt - control_dt) > 1e-9:
            raise ValueError(f"control_dt {control_dt} must be a whole multiple of physics_dt {physics_dt}")
        self.scenario = scenario
        self.controller = controller or PDController(mass=ROBOT_MASS)
        self.physics_dt, self.control_dt, self._substeps = physics_dt, control_dt, substeps
        self._scene = physics_scenario(scenario)  # + hidden obstacles that appear by events
        n_geoms = scenario.n_robots + len(self._scene.obstacles)
        self.model = compile_model(build_mjcf(self._scene, physics_dt, visuals=False), physics_dt, n_geoms)
        self.data = mujoco.MjData(self.model)
        self._visual_model = None
        # (N, 2) views onto MuJoCo's own buffers: no reshape per control step
        self._qpos, self._qvel = self.data.qpos.reshape(-1, 2), self.data.qvel.reshape(-1, 2)
        self._ctrl = self.data.ctrl.reshape(-1, 2)
        self.n = scenario.n_robots
        self.data.qpos[:] = np.asarray(scenario.starts, float).reshape(-1)
        mujoco.mj_forward(self.model, self.data)
        # Collision geom id → code: robot i → i, obstacle j → N + j, anything else −1 (never collides).
        n_obs = len(self._scene.obstacles)
        self._names = [f"robot{i}" for i in range(self.n)] + [f"obstacle{j}" for j in range(n_obs)]
        self._code = np.full(self.model.ngeom, -1, dtype=np.int64)
        for code, name in enumerate(self._names):
            self._code[self.model.geom(name).id] = code
        self._steps = 0
        self._reference, self._ref_t0 = None, 0.0
        self._active: dict[int, Contact] = {}  # pair code → episode touching now
        self._recent: dict[int, Contact] = {}  # pair code → last episode that ended
        # last step's contact rows: pair codes, their episodes, deepest penetration since (fast path)
        self._none = np.zeros(0)
        self._row_keys, self._row_contacts, self._row_depth = np.zeros(0, np.int64), [], np.zeros(0)
        self.contacts: list[Contact] = []
        self._times: list[float] = []
        self._pos: list[np.ndarray] = []
        self._ref_pos: list[np.ndarray] = []
        self._no_ref = np.full((self.n, 2), np.nan)
        self._wall = 0.0
        self._frame_cb, self._next_frame = None, 0.0
        self.unstable: dict | None = None  # set when MuJoCo reports NaN/huge state; physics stops there
        self.events = EventRunner(self)  # the scenario's timed disturbances, applied at control steps
        # Optional CBF safety filter between the controller and the actuators (controllers/safety.py).
        self._mass = float(getattr(self.controller, "mass", ROBOT_MASS))
        self._force_limit = float(getattr(self.controller, "force_limit", math.inf))
        self.safety = None
        if safety is not None:
            limit = self._force_limit if math.isfinite(self._force_limit) else PDController().force_limit
            self.safety = safety.resolved(scenario.robot_radius, self._mass, limit)
            self._safety_count = np.zeros(self.n, np.int64)  # control steps where it changed the command
            self._safety_fallback = np.zeros(self.n, np.int64)  # of those: infeasible QP / inside margin
            self._safety_h = np.full(self.n, np.inf)  # smallest barrier value seen
            self._safety_field = (None, -1)  # (ObstacleField, how many obstacles it holds)

    # ------------------------------------------------------------ state

    @property
    def time(self) -> float:
        return self._steps * self.physics_dt

    def positions(self) -> np.ndarray:
        return self.data.qpos.reshape(self.n, 2).copy()

    def velocities(self) -> np.ndarray:
        return self.data.qvel.reshape(self.n, 2).copy()

    def visual_model(self) -> mujoco.MjModel:
        """The same scene with floor, robot discs and goal marks, for cameras (same qpos layout)."""
        if self._visual_model is None:
            xml = build_mjcf(self._scene, self.physics_dt, visuals=True)
            self._visual_model = compile_model(xml, self.physics_dt)
            self.events.hide(self._visual_model)
        return self._visual_model

    def active_contacts(self) -> list[Contact]:
        return list(self._active.values())

    # ------------------------------------------------------------ driving

    def follow(self, reference, t0: float | None = None) -> None:
        """Track `reference` from now on; its t = 0 is sim time t0 (default: now)."""
        if reference.n_robots != self.n:
            raise ValueError(f"reference has {reference.n_robots} robots, the scene has {self.n}")
        self._reference, self._ref_t0 = reference, self.time if t0 is None else float(t0)

    def apply_impulse(self, robot: int, dv) -> None:
        """Instantaneous velocity change dv (m/s, 2D) of one robot: a disturbance."""
        self.data.qvel[2 * robot : 2 * robot + 2] += np.asarray(dv, float)

    def run_until(self, t_end: float, on_frame=None) -> None:
        """Step physics to sim time t_end. on_frame(sim) is called at multiples of 1/on_frame.fps
        (default 30) of sim time, t_end included when it falls on one."""
        wall0 = _time.perf_counter()
        m, d, sub = self.model, self.data, self._substeps
        end_step = math.ceil(t_end / self.physics_dt - 1e-6)
        frame_dt = 1.0 / getattr(on_frame, "fps", 30.0) if on_frame is not None else math.inf
        if on_frame is not None and on_frame is not self._frame_cb:
            self._frame_cb, self._next_frame = on_frame, self.time
        step = mujoco.mj_step
        while self._steps < end_step:
            if self.unstable is not None:
                # The state is MuJoCo's reset, not the scenario's: the clock runs on, physics does not.
                self._steps = end_step
                break
            if on_frame is not None and self.time >= self._next_frame - 1e-9:
                on_frame(self)
                self._next_frame += frame_dt
            if self._steps % sub == 0:
                self._control()
            step(m, d)
            self._steps += 1
            if d.ncon or self._active:
                if self._check_stability():  # a reset stacks robots at the origin: no contacts from that
                    continue
                self._record_contacts()
        if on_frame is not None and self.time >= self._next_frame - 1e-9:
            on_frame(self)
            self._next_frame += frame_dt
        self._wall += _time.perf_counter() - wall0

    def _check_stability(self) -> bool:
        """True (and `unstable` set) once MuJoCo has warned of a bad state or control."""
        if self.unstable is None:
            counts = {k: int(self.data.warning[w].number) for k, w in _INSTABILITY.items()}
            if any(counts.values()) or not np.isfinite(self._qpos).all():
                self.unstable = {
                    "stable": False,
                    "unstable_at_s": round(self.time, 4),
                    "warnings": {k: v for k, v in counts.items() if v},
                    "message": _WARNINGS[-1] if _WARNINGS else "non-finite robot state",
                }
        return self.unstable is not None

    def _control(self) -> None:
        t = self._steps * self.physics_dt
        if self._check_stability():
            return
        if t >= self.events.next_time - 1e-9:
            self.events.apply_due(self, t)
        self._times.append(t)
        self._pos.append(self._qpos.copy())
        if self._reference is None:
            self._ctrl[:] = 0.0 if self.safety is None else self._safe(np.zeros((self.n, 2)))
            self._ref_pos.append(self._no_ref)
            return
        p_ref, v_ref, a_ref = self._reference.sample(t - self._ref_t0)
        if self.events.active:
            p_ref, v_ref, a_ref = self.events.filter(p_ref, v_ref, a_ref, self.control_dt)
        force = self.controller.command(self._qpos, self._qvel, p_ref, v_ref, a_ref)
        self._ctrl[:] = force if self.safety is None else self._safe(force)
        self._ref_pos.append(p_ref.copy())

    def _safe(self, force: np.ndarray) -> np.ndarray:
        """The controller's forces through the safety filter; only changed rows are rewritten, so a step
        without an active constraint sends exactly the controller's forces."""
        obstacles = self.events.obstacles  # the scenario's plus those that have appeared
        if self._safety_field[1] != len(obstacles):
            self._safety_field = (ObstacleField(obstacles) if obstacles else None, len(obstacles))
        res = self.safety.solve(
            self._qpos, self._qvel, force / self._mass, self._safety_field[0], self.events.stopped
        )
        np.minimum(self._safety_h, res.h_min, out=self._safety_h)
        if not res.changed.any():
            return force
        rows = res.changed
        f = res.acc[rows] * self._mass
        norm = np.hypot(f[:, 0], f[:, 1])
        over = norm > self._force_limit  # the actuator limit stays the last word
        f[over] *= (self._force_limit / norm[over])[:, None]
        force = force.copy()
        force[rows] = f
        self._safety_count += rows
        self._safety_fallback += rows & res.infeasible
        return force

    def safety_summary(self) -> dict | None:
        """report.json's `execution.safety_filter`: config, per-robot interventions, lowest barrier."""
        if self.safety is None:
            return None
        return {
            "enabled": True,
            **self.safety.to_dict(),
            "interventions": self._safety_count.tolist(),
            "fallback_steps": self._safety_fallback.tolist(),
            "total_interventions": int(self._safety_count.sum()),
            "min_barrier": [float(h) if np.isfinite(h) else None for h in self._safety_h],
        }

    def _record_contacts(self) -> None:
        """Open, extend or close contact episodes from this step's contacts.

        Contacts persist over many steps (robots pressing together), so the usual case — the same
        pairs as last step — is one vectorised depth update; episodes change only on the slow path.
        """
        d = self.data
        if d.ncon:
            con = d.contact
            codes = self._code[con.geom]  # (ncon, 2); only robots and obstacles collide at all
            keys = codes.min(axis=1) * len(self._names) + codes.max(axis=1)
            depths = -con.dist
        else:
            keys = depths = self._none
        if keys.shape == self._row_keys.shape and (keys == self._row_keys).all():
            np.maximum(self._row_depth, depths, out=self._row_depth)
            return
        self._sync_depths()
        active, now = self._active, []
        for row, key in enumerate(keys.tolist()):
            c = active.get(key)
            if c is None:
                c = self._recent.pop(key, None)
                if c is not None and self.time - c.end_s <= self.contact_merge_s:
                    c.end_s = None  # the same encounter touching again after a rebound
                else:
                    lo, hi = divmod(key, len(self._names))
                    x, y = con.pos[row, :2]
                    c = Contact(self.time, self._names[lo], self._names[hi], 0.0, (float(x), float(y)))
                    self.contacts.append(c)
                active[key] = c
            now.append(c)
        for key in set(active) - set(keys.tolist()):
            c = self._recent[key] = active.pop(key)
            c.end_s = self.time
        self._row_keys, self._row_contacts = keys.copy(), now
        self._row_depth = np.maximum(depths, 0.0)

    def _sync_depths(self) -> None:
        """Fold the per-row depth maxima of the current contact rows into their episodes."""
        for c, depth in zip(self._row_contacts, self._row_depth.tolist()):
            if depth > c.depth_m:
                c.depth_m = depth

    # ------------------------------------------------------------ results

    def final_positions(self) -> np.ndarray:
        """Where the robots are now; after an instability, where they were last seen in valid physics."""
        if self.unstable is not None and self._pos:
            return self._pos[-1].copy()
        return self.positions()

    def execution(self, goal_tolerance: float = 0.1) -> Execution:
        self._sync_depths()
        times = np.array(self._times)
        pos = np.stack(self._pos, axis=1) if self._pos else self.positions()[:, None]
        ref = np.stack(self._ref_pos, axis=1) if self._ref_pos else np.full_like(pos, np.nan)
        err = np.linalg.norm(pos - ref, axis=-1)
        tracking = float(np.nanmax(err)) if np.isfinite(err).any() else 0.0
        min_dist = None
        if self.n > 1:
            i, j = np.triu_indices(self.n, k=1)
            min_dist = float(np.linalg.norm(pos[i] - pos[j], axis=-1).min())
            final = self.final_positions()
            min_dist = min(min_dist, float(np.linalg.norm(final[i] - final[j], axis=-1).min()))
        clearance = None
        if self.scenario.obstacles:
            clearance = float(self.scenario.obstacle_field.sdf(pos).min())
        goal_err = np.linalg.norm(self.final_positions() - self.scenario.goals, axis=-1)
        return Execution(
            contacts=list(self.contacts),
            min_robot_distance_m=min_dist,
            min_obstacle_clearance_m=clearance,
            max_tracking_error_m=tracking,
            goal_error_m=[float(e) for e in goal_err],
            reached=[bool(e <= goal_tolerance) for e in goal_err],
            goal_tolerance=goal_tolerance,
            sim_seconds=self.time,
            wall_seconds=self._wall,
            physics_dt=self.physics_dt,
            control_dt=self.control_dt,
            times=times,
            positions=pos,
            events=list(self.events.log),
            safety_filter=self.safety_summary(),
            physics=self.unstable or {"stable": True},
        )


def execute(
    scenario: Scenario,
    reference,
    *,
    settle_s: float = 1.0,
    goal_tolerance: float = 0.1,
    video=None,
    progress: bool = False,
    controller=None,
    physics_dt: float = 0.002,
    safety: SafetyFilter | None = None,
) -> Execution:
    """Run `reference` from the scenario's starts until its end plus `settle_s`; report what happened.

    video: None, a path (.mp4, or .gif) to render to, or a recorder object called with on_frame(sim).
    safety: a SafetyFilter between controller and actuators (None: off, the default).
    """
    sim = Simulation(
        scenario, controller=controller, physics_dt=physics_dt, control_dt=reference.control_dt, safety=safety
    )
    sim.follow(reference)
    t_end = reference.duration_s + settle_s
    recorder, owned = video, False
    if isinstance(video, (str, Path)):
        from simplan.render import VideoRecorder

        recorder, owned = VideoRecorder(video), True
    try:
        from tqdm import tqdm

        with tqdm(total=round(t_end, 2), unit="sim s", disable=not progress, leave=False) as bar:
            while sim.time < t_end - 1e-9:
                before = sim.time
                sim.run_until(min(t_end, before + 0.5), on_frame=recorder)
                bar.update(round(sim.time - before, 3))
    finally:
        if owned:
            recorder.close()
    result = sim.execution(goal_tolerance)
    if owned:
        result.video = str(video)
    return result
