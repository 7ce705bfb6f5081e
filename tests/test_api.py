"""The public API as a notebook or script uses it: real planners, real MuJoCo, real files read back."""

import json

import imageio.v3 as iio
import numpy as np
import pytest

import simplan


@pytest.fixture(scope="module")
def swap4():
    return simplan.run("swap-4", planner="straight", seed=0, progress=False)  # straight: head-on contacts


@pytest.fixture(scope="module")
def clean_run():
    sc = simplan.make_scenario([[-2, 0], [2, 1.5]], [[2, 0], [-2, 1.5]], name="lanes")
    return simplan.run(sc, planner="straight", progress=False)


def test_run_carries_typed_values_and_the_report(swap4):
    assert isinstance(swap4, simplan.Run)
    assert isinstance(swap4.plan, simplan.Plan) and isinstance(swap4.reference, simplan.Reference)
    assert isinstance(swap4.execution, simplan.Execution) and isinstance(swap4.scenario, simplan.Scenario)
    assert swap4.success is False and swap4.report["execution"]["robot_robot_contacts"] > 0
    assert swap4.execution.positions.shape[:2] == (4, len(swap4.execution.times))
    assert swap4.report["execution"] == swap4.execution.to_dict()
    assert "FAILED" in repr(swap4)


def test_save_writes_the_run_folder_and_refuses_to_overwrite(swap4, tmp_path):
    out = swap4.save(tmp_path / "run")
    assert sorted(p.name for p in out.iterdir()) == ["plan.npz", "report.html", "report.json", "run.png"]
    assert json.loads((out / "report.json").read_text())["success"] is False
    img = iio.imread(out / "run.png")
    assert img.ndim == 3 and img.shape[1] > img.shape[0] > 300  # map + timelines side by side
    assert len(np.unique(img.reshape(-1, img.shape[2]), axis=0)) > 50  # a real picture, not a blank canvas
    red = (img[..., 0] > 200) & (img[..., 1] < 80) & (img[..., 2] < 80)
    assert red.sum() > 30  # contacts are marked in red
    with pytest.raises(simplan.UserError, match="refusing to overwrite"):
        swap4.save(out)
    assert simplan.load_scenario(json.loads((out / "report.json").read_text())["scenario_spec"]).n_robots == 4


def test_contact_free_run_has_no_red_marks(clean_run, tmp_path):
    assert clean_run.success
    img = iio.imread(clean_run.plot(tmp_path / "lanes.png"))
    red = (img[..., 0] > 200) & (img[..., 1] < 60) & (img[..., 2] < 60)
    assert red.sum() < 30  # only the thin dotted contact-distance line


def test_plot_draws_one_robot_no_obstacles_and_plan_only(tmp_path):
    from simplan.plots import run_figure, save_figure

    one = simplan.make_scenario([[0, 0]], [[2, 1]], name="one")
    run = simplan.run(one, planner="straight", progress=False)
    assert run.success
    assert iio.imread(run.plot(tmp_path / "one.png")).shape[0] > 300
    s = simplan.load_scenario("obstacle-swap-4")
    path = save_figure(run_figure(s, simplan.make_plan(s, "straight")), tmp_path / "plan.png")
    assert iio.imread(path).std() > 10


def test_failed_execution_still_draws(tmp_path):
    from simplan.plots import run_figure, save_figure
    from simplan.sim import Simulation

    s = simplan.load_scenario("obstacle-swap-4")
    sim = Simulation(s)
    sim.run_until(0.05)  # no reference at all: aborted straight away
    path = save_figure(run_figure(s, None, sim.execution()), tmp_path / "aborted.png")
    assert iio.imread(path).std() > 10


def test_animation_gif_decodes_with_moving_robots(swap4, tmp_path):
    anim = swap4.animate(tmp_path / "a.gif", fps=5, size_px=160)
    frames = iio.imread(anim.path, index=None)
    assert frames.shape[0] == anim.frames == int(swap4.execution.sim_seconds * 5) + 1
    assert frames.shape[1:3] == (160, 160)
    assert np.abs(frames[0].astype(int) - frames[len(frames) // 2]).mean() > 1  # robots moved
    assert 'src="data:image/gif;base64,' in anim._repr_html_()


def test_closed_loop_through_the_api(tmp_path):
    # orca-bias, not straight: straight plans swap-2's robots through each other, and the loop never
    # follows a plan that fails the exact check
    run = simplan.run("swap-2", planner="orca-bias", closed_loop=True, time_limit=3.0, progress=False)
    assert run.closed_loop and run.report["closed_loop"]["replans"] >= 1
    assert "safety_filter" in run.report["execution"]  # on by default in the closed loop
    assert not any(k.startswith("_") for k in run.report)
    out = run.save(tmp_path / "cl")
    assert "_execution" not in json.loads((out / "report.json").read_text())


def test_notebook_display(clean_run):
    page = clean_run._repr_html_()
    assert "<table" in page and "SUCCESS" in page and "data:image/png;base64," in page


@pytest.mark.parametrize(
    "call, fragment",
    [
        (lambda: simplan.run("swap-1"), "swap-N needs N ≥ 2"),
        (lambda: simplan.run("swap-4", "no-such-planner"), "unknown planner"),
        (lambda: simplan.run("swap-4", "straight", preset="fast"), "planner 'straight'"),
        (lambda: simplan.run("swap-4", "straight", seed=1.5), "seed"),
        (lambda: simplan.run("swap-4", "straight", video="v.avi"), ".mp4 or .gif"),
        (lambda: simplan.run("swap-4", "straight", closed_loop=True, time_limit=-1), "time_limit"),
        (lambda: simplan.make_scenario([[0, 0], [0.1, 0]], [[3, 0], [4, 0]]), "closer than 2·robot_radius"),
        (lambda: simplan.make_scenario([[0, 0]], [[1, 1]], robot_radius=-1), "robot_radius"),
        (lambda: simplan.load_scenario({"robots": "x"}), "robots"),
        (lambda: simplan.execute("swap-4", "missing.npz"), "plan file not found"),
    ],
)
def test_bad_input_is_one_user_error(call, fragment):
    with pytest.raises(simplan.UserError) as e:
        call()
    assert fragment in str(e.value) and "\n" not in str(e.value)


def test_in_code_scenario_and_plan_object_execute():
    sc = simplan.make_scenario([[0, 0], [0, 2]], [[3, 0], [3, 2]], obstacles=[simplan.Circle((1.5, 4.0), 0.5)])
    plan = simplan.make_plan(sc, "straight")
    ref = simplan.time_plan(plan, sc)
    assert ref.duration_s > 0
    run = simplan.execute(sc, plan, progress=False)
    assert run.success and run.report["plan"]["wall_seconds"] is None
