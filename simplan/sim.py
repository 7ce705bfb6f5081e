"""Execute a Reference in MuJoCo: disc robots on slide joints, PD-controlled, with every contact recorded.

The scene is simplan.scene's MJCF; the scenario's events are applied by simplan.disturbances; results
are simplan.execution's types. Physics runs at `physics_dt` (2 ms), control at `control_dt` (10 ms,
100 Hz). Contacts are episodes: a pair touching over consecutive physics steps is one contact (and so is a
rebound that touches again within 0.25 s), recorded with its start time and largest penetration
depth. `Simulation` is incremental (follow a reference, run to a time, look at the state, follow
another), so a closed loop can replan from simulated state. An optional safety filter
(`safety=SafetyFilter()`, controllers/safety.py) sits between controller and actuators; off by default.
"""

from __future__ import annotations

import math
import time as _time

import mujoco
import numpy as np
from tqdm.auto import tqdm  # a widget in notebooks, a text bar in terminals

from controllers.pd import PDController
from controllers.safety import SafetyFilter
from simplan.disturbances import EventRunner, physics_scenario
from simplan.execution import Contact, Execution
from simplan.geometry import ObstacleField
from simplan.scenario import Scenario
from simplan.scene import ROBOT_MASS, build_mjcf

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


def compile_model(xml: str, physics_dt: float, n_geoms: int | None = None) -> mujoco.MjModel:
    """Compile our own MJCF and check that its options are the code's (no flag disabled, our timestep)."""
    model = mujoco.MjModel.from_xml_string(xml)
    if model.opt.disableflags or model.opt.enableflags or abs(model.opt.timestep - physics_dt) > 1e-12:
        raise RuntimeError("MJCF options differ from the code's: the scene XML was tampered with")
    if n_geoms is not None and model.ngeom != n_geoms:
        raise RuntimeError(f"MJCF has {model.ngeom} geoms, expected {n_geoms}")
    return model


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

    def compiled_models(self) -> list[mujoco.MjModel]:
        """The physics model, and its visual twin once a camera asked for it (events move both)."""
        return [self.model] + ([self._visual_model] if self._visual_model is not None else [])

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
            # one robot against the later ones: memory O(N·T), not O(N²·T) (100 robots: 10 GB)
            min_dist = min(float(np.linalg.norm(pos[a] - pos[a + 1 :], axis=-1).min()) for a in range(self.n - 1))
            final = self.final_positions()
            i, j = np.triu_indices(self.n, k=1)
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
            reference_positions=ref,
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
    on_frame=None,
    progress: bool = False,
    controller=None,
    physics_dt: float = 0.002,
    safety: SafetyFilter | None = None,
) -> Execution:
    """Run `reference` from the scenario's starts until its end plus `settle_s`; report what happened.

    on_frame: a callable on_frame(sim) called at its `fps` of sim time (a recorder: simplan.render).
    safety: a SafetyFilter between controller and actuators (None: off, the default).
    """
    sim = Simulation(
        scenario, controller=controller, physics_dt=physics_dt, control_dt=reference.control_dt, safety=safety
    )
    sim.follow(reference)
    t_end = reference.duration_s + settle_s
    with tqdm(total=round(t_end, 2), unit="sim s", disable=not progress, leave=False) as bar:
        while sim.time < t_end - 1e-9:
            before = sim.time
            sim.run_until(min(t_end, before + 0.5), on_frame=on_frame)
            bar.update(round(sim.time - before, 3))
    return sim.execution(goal_tolerance)
