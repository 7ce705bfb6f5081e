"""The diffusion process against its closed forms (computed independently in numpy float64)."""

import math

import numpy as np
import pytest
import torch

from planners.diffusion.process import (
    DiffusionSchedule,
    ScheduleConfig,
    averaged_last_step,
    sample_ddim,
    sample_ddpm,
)
from simplan.errors import UserError

K = 1000


def cosine_ab_by_hand(K: int) -> tuple[np.ndarray, np.ndarray]:
    """Nichol & Dhariwal: ᾱ(t) = f(t)/f(0), f(t) = cos²((t/K + s)/(1 + s) · π/2), β ≤ 0.999."""
    s = 0.008
    f = [math.cos((t / K + s) / (1 + s) * math.pi / 2) ** 2 for t in range(K + 1)]
    betas = np.array([min(1 - f[t + 1] / f[t], 0.999) for t in range(K)])
    return betas, np.cumprod(1 - betas)


@pytest.fixture(scope="module")
def sched():
    return DiffusionSchedule(ScheduleConfig(K=K, schedule="cosine"))


def test_schedule_tables(sched):
    betas, ab = cosine_ab_by_hand(K)
    np.testing.assert_allclose(sched.betas.numpy(), betas, rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(sched.alphas_cumprod.numpy(), ab, rtol=1e-5, atol=1e-12)
    np.testing.assert_allclose(sched.alphas_cumprod_prev.numpy(), np.r_[1.0, ab[:-1]], rtol=1e-5)
    assert sched.betas.dtype == torch.float32
    assert torch.all(sched.alphas_cumprod[1:] < sched.alphas_cumprod[:-1])
    assert sched.alphas_cumprod[-1] < 1e-6  # X_K is (numerically) pure noise


def test_linear_schedule_valid():
    s = DiffusionSchedule(ScheduleConfig(schedule="linear"))
    np.testing.assert_allclose(s.betas[[0, -1]].numpy(), [1e-4, 0.02], rtol=1e-6)
    assert torch.all(torch.isfinite(s.post_logvar))


def test_bad_schedule_config():
    with pytest.raises(UserError):
        ScheduleConfig(schedule="quadratic")
    with pytest.raises(UserError):
        ScheduleConfig(K=1)
    assert ScheduleConfig.from_dict(ScheduleConfig(K=50).to_dict()) == ScheduleConfig(K=50)


@pytest.mark.parametrize("k", [0, 1, 17, 500, 998, 999])
def test_posterior_matches_closed_form(sched, k):
    betas, ab = cosine_ab_by_hand(K)
    ab_prev = 1.0 if k == 0 else ab[k - 1]
    rng = np.random.default_rng(k)
    x0, xk = rng.normal(size=(3, 60, 2)) * 0.3, rng.normal(size=(3, 60, 2))
    mean_ref = (math.sqrt(ab_prev) * betas[k] / (1 - ab[k])) * x0 + (
        math.sqrt(1 - betas[k]) * (1 - ab_prev) / (1 - ab[k])
    ) * xk
    var_ref = (1 - ab_prev) / (1 - ab[k]) * betas[k]
    mean, var, logvar = sched.posterior(torch.tensor(x0).float(), torch.tensor(xk).float(), k)
    np.testing.assert_allclose(mean.numpy(), mean_ref, rtol=1e-5, atol=1e-5)
    np.testing.assert_allclose(float(var.flatten()[0]), var_ref, rtol=1e-5, atol=1e-12)
    assert torch.isfinite(logvar).all()
    if k > 0:
        np.testing.assert_allclose(float(logvar.flatten()[0]), math.log(var_ref), rtol=1e-5)


def test_q_sample_statistics(sched):
    g = torch.Generator().manual_seed(0)
    x0 = torch.linspace(-0.5, 0.5, 120).reshape(1, 60, 2).expand(4000, 60, 2)
    for k in (10, 300, 900):
        xk = sched.q_sample(x0, k, torch.randn(x0.shape, generator=g))
        ab = float(sched.alphas_cumprod[k])
        np.testing.assert_allclose(xk.mean(0).numpy(), math.sqrt(ab) * x0[0].numpy(), atol=0.06)
        np.testing.assert_allclose(xk.var(0).mean().item(), 1 - ab, rtol=0.03)


def test_predict_x0_and_eps_roundtrip(sched):
    g = torch.Generator().manual_seed(1)
    x0 = torch.randn(1000, 60, 2, generator=g) * 0.3
    eps = torch.randn(1000, 60, 2, generator=g)
    k = torch.arange(1000)  # every timestep, one per batch element
    xk = sched.q_sample(x0, k, eps)
    # float32 error is amplified by 1/√ᾱ_k at the noisy end
    tol = (1e-5 * sched.sqrt_recip_ab[k]).reshape(-1, 1, 1)
    assert torch.all((sched.predict_x0(xk, k, eps) - x0).abs() <= tol)
    assert torch.allclose(sched.eps_from_x0(xk, k, x0), eps, atol=1e-3)


@pytest.mark.parametrize("k,k_prev", [(999, 996), (500, 499), (300, 0), (5, -1), (0, -1)])
def test_ddim_eta0_is_q_sample_at_k_prev(sched, k, k_prev):
    g = torch.Generator().manual_seed(2)
    x0 = torch.randn(8, 60, 2, generator=g) * 0.3
    eps = torch.randn(8, 60, 2, generator=g)
    xk = sched.q_sample(x0, k, eps)
    x_prev = sched.ddim_step(xk, k, k_prev, x0, eps, eta=0.0)
    expect = x0 if k_prev == -1 else sched.q_sample(x0, k_prev, eps)
    assert torch.equal(x_prev, expect)  # the same float32 expression, so exactly equal


def test_ddim_eta1_one_step_is_ddpm_posterior(sched):
    g = torch.Generator().manual_seed(3)
    x0, eps, z = (torch.randn(4, 60, 2, generator=g) for _ in range(3))
    k = 400
    xk = sched.q_sample(x0, k, eps)
    mean, var, _ = sched.posterior(x0, xk, k)
    x_prev = sched.ddim_step(xk, k, k - 1, x0, eps, eta=1.0, noise=z)
    torch.testing.assert_close(x_prev, mean + var.sqrt() * z, rtol=1e-4, atol=1e-5)


def test_ddpm_step_no_noise_at_k0(sched):
    x0, xk, z = torch.zeros(2, 60, 2), torch.ones(2, 60, 2), torch.ones(2, 60, 2)
    mean, _, _ = sched.posterior(x0, xk, 0)
    torch.testing.assert_close(sched.ddpm_step(xk, 0, x0, z), mean)
    k = torch.tensor([0, 5])
    out = sched.ddpm_step(xk, k, x0, z)
    torch.testing.assert_close(out[0], mean[0])
    assert not torch.allclose(out[1], sched.posterior(x0, xk, 5)[0][1])


def test_ddim_timesteps(sched):
    ts = sched.ddim_timesteps(300)
    assert len(ts) == 300 and ts[0] == K - 1 and ts[-1] == 0
    assert all(a > b for a, b in zip(ts, ts[1:], strict=False))
    assert sched.ddim_timesteps(1) == [K - 1]
    assert sched.ddim_timesteps(K) == list(range(K - 1, -1, -1))
    for bad in (0, K + 1):
        with pytest.raises(UserError):
            sched.ddim_timesteps(bad)


class Oracle(torch.nn.Module):
    """Predicts the exact ε for a known clean trajectory: samplers must then return it."""

    def __init__(self, sched, x0):
        super().__init__()
        self.w = torch.nn.Parameter(torch.zeros(()))
        self.sched, self.x0 = sched, x0

    def forward(self, x, k):
        return self.sched.eps_from_x0(x, k, self.x0.expand_as(x))


def _target():
    t = torch.linspace(0, 1, 60)
    return torch.stack([0.4 * t, 0.2 * torch.sin(math.pi * t)], -1)[None]


def test_sample_ddim_oracle_recovers_x0(sched):
    x0 = _target()
    out = sample_ddim(Oracle(sched, x0), sched, (5, 60, 2), 20, torch.Generator().manual_seed(0))
    assert out.shape == (5, 60, 2) and out.dtype == torch.float32
    torch.testing.assert_close(out, x0.expand(5, 60, 2), rtol=0, atol=1e-5)


def test_averaged_last_step_keeps_an_exactly_denoised_sample_and_is_seeded(sched):
    x0 = _target()
    out = sample_ddim(Oracle(sched, x0), sched, (5, 60, 2), 20, torch.Generator().manual_seed(0), final_average=4)
    torch.testing.assert_close(out, x0.expand(5, 60, 2), rtol=0, atol=1e-5)
    zero = Oracle(sched, x0)
    zero.forward = lambda x, k: torch.zeros_like(x)  # leaves all the noise: the mean of m draws
    x = x0.expand(200, 60, 2).contiguous()
    one = averaged_last_step(zero, sched, x, 1, torch.Generator().manual_seed(3)) - x
    many = averaged_last_step(zero, sched, x, 16, torch.Generator().manual_seed(3)) - x
    assert 3.0 < float(one[:, 1:].std() / many[:, 1:].std()) < 5.0  # ≈ √16
    assert torch.all(many[:, 0] == 0)
    again = averaged_last_step(zero, sched, x, 16, torch.Generator().manual_seed(3)) - x
    assert torch.equal(many, again)


def test_sample_ddpm_oracle_and_reproducible():
    s = DiffusionSchedule(ScheduleConfig(K=50))
    x0 = _target()
    out = sample_ddpm(Oracle(s, x0), s, (3, 60, 2), torch.Generator().manual_seed(0))
    torch.testing.assert_close(out, x0.expand(3, 60, 2), rtol=0, atol=1e-5)
    zero = Oracle(s, x0)
    zero.forward = lambda x, k: torch.zeros_like(x)
    a = sample_ddim(zero, s, (3, 60, 2), 10, torch.Generator().manual_seed(7), eta=1.0)
    b = sample_ddim(zero, s, (3, 60, 2), 10, torch.Generator().manual_seed(7), eta=1.0)
    assert torch.equal(a, b) and torch.all(a[:, 0] == 0)


def test_loss_is_seeded_and_pins_start(sched):
    seen = {}

    def model(x, k):
        seen["x"] = x
        return torch.zeros_like(x)

    x0 = torch.zeros(16, 60, 2)
    a = sched.loss(model, x0, torch.Generator().manual_seed(0))
    b = sched.loss(model, x0, torch.Generator().manual_seed(0))
    assert torch.equal(a, b)
    assert torch.all(seen["x"][:, 0] == 0) and seen["x"][:, 1:].abs().sum() > 0
