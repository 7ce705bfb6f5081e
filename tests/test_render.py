"""Off-screen video: a real mp4 (and gif) that decodes back with the expected frames.

Rendering runs in a subprocess: MUJOCO_GL must be chosen before mujoco is imported, and the other
test modules of this session import it at collection time.
"""

import json
import math
import os
import subprocess
import sys
import textwrap

import imageio.v3 as iio
import numpy as np
import pytest

from simplan import render
from simplan.errors import UserError

SCRIPT = textwrap.dedent(
    """
    import json, sys
    import numpy as np
    from simplan.render import select_gl_backend
    backend = select_gl_backend()
    from planners.straight import StraightPlanner
    from simplan.render import VideoRecorder, recording
    from simplan.scenario import Scenario
    from simplan.sim import Simulation, execute
    from simplan.timing import time_plan

    # head-on pair over 3 m: the contact flash must show up
    sc = Scenario("t", np.array([[-1.5, 0.0], [1.5, 0.0]]), np.array([[1.5, 0.0], [-1.5, 0.0]]))
    ref = time_plan(StraightPlanner().plan(sc), sc.limits)
    with recording(sys.argv[1]) as rec:
        ex = execute(sc, ref, settle_s=0.2, on_frame=rec)
    video = str(rec.path)
    sim = Simulation(sc)
    sim.follow(ref)
    with VideoRecorder(sys.argv[2], width=320, height=240) as rec:
        sim.run_until(0.5, on_frame=rec)
    print(json.dumps({"backend": backend, "sim_seconds": ex.sim_seconds, "video": video,
                      "contact_s": ex.contacts[0].time_s, "gif_frames": rec.frames}))
    """
)


def test_mp4_and_gif_decode_back_with_expected_frames(tmp_path):
    mp4, gif = tmp_path / "run.mp4", tmp_path / "short.gif"
    env = {k: v for k, v in os.environ.items() if k not in ("MUJOCO_GL", "PYOPENGL_PLATFORM")}
    res = subprocess.run(
        [sys.executable, "-c", SCRIPT, str(mp4), str(gif)],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
    )
    if res.returncode != 0 and "no off-screen OpenGL backend" in res.stderr:
        pytest.skip("no GL backend on this machine")
    assert res.returncode == 0, res.stderr[-2000:]
    out = json.loads(res.stdout.strip().splitlines()[-1])
    assert out["backend"] in ("egl", "osmesa")
    assert out["video"] == str(mp4)

    frames = iio.imread(mp4)
    expected = math.floor(out["sim_seconds"] * 30 + 1e-6) + 1  # 30 fps of sim time, t = 0 included
    assert frames.shape == (expected, 480, 640, 3)
    assert all(f.std() > 5 for f in frames[:: len(frames) // 10])  # not blank
    assert np.abs(frames[-1].astype(int) - frames[0].astype(int)).mean() > 0.5  # robots moved
    # robot 0 is tab10 blue: present in the first frame
    blue = (frames[0][..., 2] > 150) & (frames[0][..., 0] < 80)
    assert blue.sum() > 200

    # the contact flash: strongly red pixels only after the contact starts
    def red(f):
        return ((f[..., 0] > 200) & (f[..., 1] < 70) & (f[..., 2] < 70)).sum()

    k = int(out["contact_s"] * 30)
    assert red(frames[max(0, k - 10)]) < 20
    assert max(red(f) for f in frames[k : k + 6]) > 100

    g = iio.imread(gif)
    assert g.shape[1:3] == (240, 320) and 2 <= g.shape[0] <= out["gif_frames"] == 16


def test_no_backend_is_a_user_error_with_install_hint(monkeypatch):
    monkeypatch.delenv("MUJOCO_GL", raising=False)
    monkeypatch.setattr(render, "_probe", lambda backend, timeout=60.0: False)
    with pytest.raises(UserError, match="apt-get install"):
        render.select_gl_backend()
    assert render.select_gl_backend(required=False) is None
    assert "MUJOCO_GL" not in os.environ


def test_user_choice_of_backend_is_respected(monkeypatch):
    """A MUJOCO_GL the user set is the only one tried, and its failure is reported as such."""
    monkeypatch.setenv("MUJOCO_GL", "osmesa")
    tried = []
    monkeypatch.setattr(render, "_probe", lambda backend, timeout=60.0: tried.append(backend) or True)
    assert render.select_gl_backend() == "osmesa" and tried == ["osmesa"]
    monkeypatch.setattr(render, "_probe", lambda backend, timeout=60.0: False)
    with pytest.raises(UserError, match="MUJOCO_GL=osmesa is set but cannot render"):
        render.select_gl_backend()
    monkeypatch.setenv("MUJOCO_GL", "bogus")
    with pytest.raises(UserError, match="not a MuJoCo GL backend"):
        render.select_gl_backend(required=False)


def test_bad_video_path_is_a_user_error(tmp_path):
    with pytest.raises(UserError):
        render.VideoRecorder(tmp_path / "video.avi")
    with pytest.raises(UserError):
        render.VideoRecorder(tmp_path / "missing" / "video.mp4")
