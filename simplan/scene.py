"""The MuJoCo scene of a scenario as MJCF text, built from the templates in `mjcf/`: robots, obstacles
with exactly the scenario's geometry, goal marks, camera; and the robot palette that scene and videos
share. Text only: no MuJoCo here (simplan.sim compiles it).
"""

from __future__ import annotations

import math
from pathlib import Path
from string import Template

import numpy as np

from mjcf import TEMPLATE_DIR
from simplan.geometry import Circle
from simplan.scenario import Scenario

ROBOT_MASS = 10.0  # kg
MODEL_NAME = "simplan-arena"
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
