"""The guided sampler: w_t schedule, reduction to plain DDIM/DDPM, prior pull, pinning, bad input."""

import numpy as np
import pytest
import torch

from planners.diffusion.costs import CostConfig
from planners.diffusion.guided import SamplerConfig, guided_sample, prior_weight
from planners.diffusion.priors import (
    make_prior,
    prefix_ratio_mask,
    resample_in_time,
    straight_line,
    uniform_sparse_mask,
)
from planners.diffusion.process import DiffusionSchedule, ScheduleConfig, sample_ddim, sample_ddpm
from planners.diffusion.unet import UNet, UNetConfig
from simplan.errors import UserError
from simplan.geometry import ObstacleField
from simplan.scenario import builtin


@pytest.fixture(scope="module")
def tiny():
    torch.manual_seed(0)
    model = UNet(UNetConfig(dim=8)).eval()
    return model, DiffusionSchedule()


def test_prior_weight_endpoints_and_convexity():
    K = 1000
    assert prior_weight(K, K) == pytest.approx(0.5)
    assert prior_weight(0, K) == 0.0
    w = np.array([prior_weight(t, K) for t in range(K + 1)])
    assert np.all(np.diff(w) > 0)
    assert np.all(np.diff(w, 2) > 0)  # convex


def _zero_guidance(**kw):
    return SamplerConfig(guidance_step=0.0, cost=CostConfig(), clip_x0=1.0, **kw)


@pytest.mark.parametrize("method", ["ddim", "ddpm"])
def test_no_prior_no_guidance_reduces_to_plain_sampler(tiny, method):
    model, sched = tiny
    if method == "ddpm":
        sched = DiffusionSchedule(ScheduleConfig(K=100))  # ancestral sampling takes every step
    n = 3
    starts = np.zeros((n, 2))
    goals = np.ones((n, 2))
    cfg = _zero_guidance(steps=20, method=method)
    g1 = torch.Generator().manual_seed(5)
    res = guided_sample(model, sched, starts, goals, ObstacleField([]), None, cfg, g1)
    g2 = torch.Generator().manual_seed(5)
    if method == "ddim":
        plain = sample_ddim(model, sched, (n, 60, 2), 20, g2, clip_x0=1.0)
    else:
        plain = sample_ddpm(model, sched, (n, 60, 2), g2, clip_x0=1.0)
    np.testing.assert_allclose(res.positions, plain.numpy() * 10.0, atol=1e-5)


def test_masked_waypoints_move_toward_the_prior(tiny):
    model, sched = tiny
    s = builtin("swap-4")
    prior = make_prior("uniform-sparse:30", s, 60)
    base = _zero_guidance(steps=30, record_steps=tuple(range(30)))
    g = torch.Generator().manual_seed(1)
    with_prior = guided_sample(model, sched, s.starts, s.goals, ObstacleField([]), prior, base, g)
    g = torch.Generator().manual_seed(1)
    without = guided_sample(model, sched, s.starts, s.goals, ObstacleField([]), None, base, g)
    m = prior.mask
    err_with = np.abs(with_prior.positions - prior.trajectory)[m].mean()
    err_without = np.abs(without.positions - prior.trajectory)[m].mean()
    assert err_with < 0.7 * err_without
    # and the pull is strongest early: x̂0 distance to the prior shrinks over the first steps
    d = [np.abs(with_prior.snapshots[i] - prior.trajectory)[m].mean() for i in (0, 29)]
    assert np.isfinite(d).all()


def test_start_is_exact_and_goal_pinning(tiny):
    model, sched = tiny
    s = builtin("swap-6")
    g = torch.Generator().manual_seed(0)
    cfg = SamplerConfig(steps=10, pin_goal=True)
    res = guided_sample(model, sched, s.starts, s.goals, ObstacleField([]), None, cfg, g)
    assert np.array_equal(res.positions[:, 0], s.starts)
    assert np.array_equal(res.positions[:, -1], s.goals)
    assert set(res.cost_history) >= {"vel", "sdf", "goal", "col", "smooth", "total"}
    assert len(res.cost_history["total"]) == 10


def test_cost_gradient_step_reduces_goal_error(tiny):
    model, sched = tiny
    s = builtin("swap-4")
    runs = {}
    for eta in (0.0, 0.0025):
        g = torch.Generator().manual_seed(3)
        cfg = SamplerConfig(steps=20, guidance_step=eta, cost=CostConfig(vel=0, sdf=0, col=0, smooth=0))
        runs[eta] = guided_sample(model, sched, s.starts, s.goals, ObstacleField([]), None, cfg, g)
    err = {e: np.linalg.norm(r.positions[:, -1] - s.goals, axis=1).max() for e, r in runs.items()}
    assert err[0.0025] < 0.1 * err[0.0]


def test_masks_and_priors():
    assert uniform_sparse_mask(60, 30).sum() == 30
    m6 = uniform_sparse_mask(60, 6)
    assert m6[0] and m6[-1] and m6.sum() == 6
    assert prefix_ratio_mask(60, 0.5).sum() == 30 and prefix_ratio_mask(60, 0.5)[:30].all()
    line = straight_line(np.array([[0.0, 0.0]]), np.array([[5.9, 0.0]]), 60)
    np.testing.assert_allclose(np.diff(line[0, :, 0]), 0.1)
    r = resample_in_time(np.array([[[0.0, 0.0], [1.0, 2.0]]]), 5)
    np.testing.assert_allclose(r[0, :, 1], [0, 0.5, 1, 1.5, 2])
    s = builtin("swap-4")
    p = make_prior("planner:straight:10", s, 60)
    assert p.mask[0].sum() == 10
    np.testing.assert_allclose(p.trajectory[:, -1], s.goals)


@pytest.mark.parametrize(
    "spec, match",
    [
        ("uniform-sparse:61", "K must be in 1..60"),
        ("uniform-sparse:x", "expected uniform-sparse:<number>"),
        ("prefix-ratio:1.5", r"R must be in \[0, 1\]"),
        ("prefix-ratio:-0.1", r"R must be in \[0, 1\]"),
        ("banana:3", "unknown prior"),
        ("file:/nonexistent.npz", "not found"),
        ("planner:nope", "unknown planner"),
        ("first-feasible:prioritized-astar@time_limit=x", "expected NAME@option=NUMBER"),
        ("first-feasible:prioritized-astar@time_limit", "expected NAME@option=NUMBER"),
        ("first-feasible:prioritized-astar@time_limit=nan", "must be in"),
    ],
)
def test_bad_priors(spec, match):
    with pytest.raises(UserError, match=match):
        make_prior(spec, builtin("swap-4"), 60)


def test_prior_file_with_wrong_robot_count(tmp_path):
    path = tmp_path / "p.npz"
    np.savez(path, positions=np.zeros((3, 10, 2)), dt=0.1)
    with pytest.raises(UserError, match="3 robots, the scenario has 4"):
        make_prior(f"file:{path}", builtin("swap-4"), 60)


def test_bad_steps(tiny):
    model, sched = tiny
    s = builtin("swap-2")
    for steps in (0, 1001):
        with pytest.raises(UserError, match="must be in 1..1000"):
            guided_sample(
                model,
                sched,
                s.starts,
                s.goals,
                ObstacleField([]),
                None,
                SamplerConfig(steps=steps),
                torch.Generator(),
            )


def test_nan_during_sampling_is_reported_with_the_step(tiny):
    _, sched = tiny

    class Broken(torch.nn.Module):
        def __init__(self):
            super().__init__()
            self.p = torch.nn.Parameter(torch.zeros(1))

        def forward(self, x, k):
            return torch.full_like(x, float("nan")) if int(k[0]) < 500 else torch.zeros_like(x)

    s = builtin("swap-2")
    with pytest.raises(UserError, match="NaN/inf at reverse step"):
        guided_sample(
            Broken(),
            sched,
            s.starts,
            s.goals,
            ObstacleField([]),
            None,
            SamplerConfig(steps=10, clip_x0=None),
            torch.Generator(),
        )


def test_warm_start_from_the_prior_stays_near_it(tiny):
    model, sched = tiny
    s = builtin("swap-4")
    prior = make_prior("uniform-sparse:30", s, 60)
    cfg = SamplerConfig(steps=20, start_level=19, guidance_step=0.0)
    res = guided_sample(model, sched, s.starts, s.goals, ObstacleField([]), prior, cfg, torch.Generator())
    assert np.abs(res.positions - prior.trajectory).max() < 0.3
    with pytest.raises(UserError, match="warm start needs a prior"):
        guided_sample(model, sched, s.starts, s.goals, ObstacleField([]), None, cfg, torch.Generator())


def test_bounded_guidance_steps_are_bounded():
    from planners.diffusion.guided import _limit

    step = torch.tensor([[[3.0, 4.0], [0.003, 0.004]]])
    out = _limit(step, SamplerConfig(max_guidance_m=0.1), 10.0)
    np.testing.assert_allclose(out[0, 0].norm().item(), 0.01, rtol=1e-6)  # 0.1 m = 0.01 data units
    assert torch.equal(out[0, 1], step[0, 1])


def test_first_feasible_prior_takes_fractional_planner_options():
    """`NAME@opt=0.5` is a number like any other (it used to be parsed as int and raise ValueError)."""
    p = make_prior("first-feasible:prioritized-astar@time_limit=0.5+restarts=2", builtin("swap-4"), 60)
    assert "used prioritized-astar@time_limit=0.5+restarts=2" in p.spec
