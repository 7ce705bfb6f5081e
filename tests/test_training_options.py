"""Training options: symmetry augmentation, prediction target, min-SNR weighting, lr schedule, fine-tuning."""

import json
from dataclasses import replace

import numpy as np
import pytest
import torch
from safetensors.torch import load_file

from planners.diffusion.objective import EpsFromPrediction, augment, target_weight, training_loss
from planners.diffusion.process import DiffusionSchedule, ScheduleConfig, sample_ddim
from planners.diffusion.training import train
from planners.diffusion.unet import UNet
from planners.diffusion.weights import load_default, load_weights
from simplan.errors import UserError
from tests import test_training as base
from tests.test_training import TINY, _same_weights, curves

data, one_thread = base.data, base.one_thread  # the same fixtures (one_thread is autouse)


@pytest.mark.parametrize("mode", ["rotate", "d4"])
def test_augment_keeps_start_and_step_lengths_and_turns_directions(mode):
    x = torch.from_numpy(curves(64, seed=3))
    y = augment(x, mode, torch.Generator().manual_seed(1))
    assert torch.equal(y[:, 0], torch.zeros_like(y[:, 0]))
    steps = lambda t: torch.linalg.norm(t[:, 1:] - t[:, :-1], dim=-1)  # noqa: E731
    assert torch.allclose(steps(y), steps(x), atol=1e-6)
    heading = lambda t: torch.atan2(t[:, -1, 1], t[:, -1, 0])  # noqa: E731
    turned = (torch.remainder(heading(y) - heading(x) + np.pi, 2 * np.pi) - np.pi).abs() > 1e-3
    assert turned.float().mean() > 0.5
    if mode == "d4":  # quarter turns and mirrors: the same coordinates up to order and sign
        same = (
            torch.sort(y.abs().reshape(64, -1), dim=1).values
            == torch.sort(x.abs().reshape(64, -1), dim=1).values
        )
        assert same.all()


def test_no_augmentation_draws_nothing_and_default_loss_is_the_old_one():
    x = torch.from_numpy(curves(8))
    g = torch.Generator().manual_seed(5)
    state = g.get_state()
    assert augment(x, "none", g) is x and torch.equal(g.get_state(), state)
    sched = DiffusionSchedule(ScheduleConfig(K=100))
    net = UNet(TINY.model)
    old = sched.loss(net, x, torch.Generator().manual_seed(0))
    new = training_loss(sched, net, x, torch.Generator().manual_seed(0))
    assert torch.equal(old, new)


def test_low_k_fraction_draws_that_share_of_the_noise_levels_low():
    seen = []

    def net(x, k):
        seen.append(k)
        return torch.zeros_like(x)

    sched, x = DiffusionSchedule(ScheduleConfig(K=1000)), torch.from_numpy(curves(2000))
    training_loss(sched, net, x, torch.Generator().manual_seed(0), low_k_fraction=0.4, low_k_max=20)
    training_loss(sched, net, x, torch.Generator().manual_seed(0))
    low, plain = (float((k < 20).float().mean()) for k in seen)
    assert low == pytest.approx(0.4 + 0.6 * 0.02, abs=0.03) and plain == pytest.approx(0.02, abs=0.01)


def test_min_snr_weights_cap_the_low_noise_end():
    sched = DiffusionSchedule(ScheduleConfig(K=1000))
    k = torch.tensor([0, 500, 999])
    w = target_weight(sched, k, "eps", 5.0)
    assert w[0] < 0.01 and w[2] == pytest.approx(1.0)  # SNR ≫ 5 at k = 0, ≪ 5 at K−1
    assert torch.allclose(
        target_weight(sched, k, "x0", 5.0),
        torch.clamp(w * (sched.alphas_cumprod[k] / (1 - sched.alphas_cumprod[k])), max=5.0),
    )


@pytest.mark.parametrize("prediction", ["x0", "v"])
def test_wrapper_turns_an_exact_x0_or_v_network_into_the_exact_eps(prediction):
    sched = DiffusionSchedule(ScheduleConfig(K=1000))
    x0 = torch.from_numpy(curves(6))
    eps = torch.randn(x0.shape, generator=torch.Generator().manual_seed(0))
    k = torch.tensor([3, 100, 400, 700, 900, 990])
    xk = sched.q_sample(x0, k, eps)
    ab = sched.alphas_cumprod[k][:, None, None]
    target = x0 if prediction == "x0" else ab.sqrt() * eps - (1 - ab).sqrt() * x0

    class Oracle(torch.nn.Module):
        config = TINY.model

        def forward(self, x, kk):
            assert torch.equal(x, xk) and torch.equal(kk, k)
            return target

    got = EpsFromPrediction(Oracle(), sched, prediction)(xk, k)
    assert torch.allclose(got, eps, atol=2e-3 if prediction == "x0" else 1e-5)


def test_lr_schedule():
    cfg = replace(TINY, lr=1e-3, warmup_steps=10, lr_decay_steps=100, lr_min=1e-5)
    assert cfg.lr_at(0) == pytest.approx(1e-4) and cfg.lr_at(9) == replace(cfg, warmup_steps=0).lr_at(9) < 1e-3
    assert cfg.lr_at(50) == pytest.approx(1e-5 + 0.5 * (1e-3 - 1e-5))
    assert cfg.lr_at(100) == cfg.lr_at(5000) == pytest.approx(1e-5)
    assert all(TINY.lr_at(s) == TINY.lr for s in (0, 7, 10**6))
    for bad in (replace(TINY, warmup_steps=-1), replace(TINY, lr_min=1.0), replace(TINY, augment="flip")):
        with pytest.raises(UserError):
            bad.validate()


OPTIONS = replace(
    TINY,
    steps=24,
    checkpoint_every=12,
    ema_start=6,
    augment="rotate",
    prediction="v",
    min_snr_gamma=5.0,
    low_k_fraction=0.3,
    low_k_max=50,
    warmup_steps=5,
    lr_decay_steps=18,
)


def test_resume_with_the_options_is_bit_identical_and_they_change_the_run(data, tmp_path):
    train(data, tmp_path / "full", OPTIONS, progress=False)
    train(data, tmp_path / "split", replace(OPTIONS, steps=12), progress=False)
    train(data, tmp_path / "split", OPTIONS, resume=True, progress=False)
    _same_weights(tmp_path / "full", tmp_path / "split")
    with pytest.raises(UserError, match="different config: augment"):
        train(data, tmp_path / "split", replace(OPTIONS, augment="d4"), resume=True, progress=False)
    train(data, tmp_path / "plain", replace(OPTIONS, augment="none"), progress=False)
    a, b = (
        load_file(str(tmp_path / "full" / "weights.safetensors")),
        load_file(str(tmp_path / "plain" / "weights.safetensors")),
    )
    assert any(not torch.equal(a[k], b[k]) for k in a)
    model, meta = load_weights(tmp_path / "full" / "weights")
    assert meta["prediction"] == "v" and isinstance(model, EpsFromPrediction)
    x = sample_ddim(
        model, DiffusionSchedule(ScheduleConfig()), (3, 60, 2), 5, torch.Generator().manual_seed(0)
    )
    assert torch.isfinite(x).all() and torch.equal(x[:, 0], torch.zeros(3, 2))


def test_fine_tune_starts_from_the_given_weights(data, tmp_path):
    train(data, tmp_path / "base", replace(TINY, steps=10), progress=False)
    base = load_file(str(tmp_path / "base" / "weights.safetensors"))
    init = str(tmp_path / "base" / "weights")
    cfg = replace(TINY, steps=1, lr=1e-4, init_from=init)
    train(data, tmp_path / "tuned", cfg, progress=False)
    moved = load_file(str(tmp_path / "tuned" / "checkpoint.safetensors"))
    # one Adam step moves each parameter by about lr; a fresh init would differ by far more
    assert max(float((moved[f"model.{k}"] - v).abs().max()) for k, v in base.items()) < 1.5e-4
    meta = json.loads((tmp_path / "tuned" / "weights.json").read_text())
    assert meta["train_config"]["init_from"] == init and len(meta["init_sha256"]) == 64
    with pytest.raises(UserError, match="prediction|predict"):
        train(data, tmp_path / "v", replace(cfg, prediction="v"), progress=False)


def test_shipped_weights_load_as_the_plain_eps_network():
    model, meta = load_default()
    assert type(model) is UNet and meta.get("prediction", "eps") == "eps"


def test_every_shipped_model_loads_by_name_and_samples_from_the_origin():
    from planners.diffusion.weights import DEFAULT_DIR

    names = sorted(p.stem for p in DEFAULT_DIR.glob("*.json"))
    assert "default" in names
    for name in names:
        model, meta = load_weights(name)  # a bare shipped name resolves to planners/diffusion/weights/
        assert meta["steps_trained"] > 0 and (DEFAULT_DIR / f"{name}.safetensors").stat().st_size < 20 * 2**20
        sched = DiffusionSchedule(ScheduleConfig.from_dict(meta["schedule"]))
        x = sample_ddim(model, sched, (4, 60, 2), 5, torch.Generator().manual_seed(0), clip_x0=3.0)
        assert torch.isfinite(x).all() and torch.equal(x[:, 0], torch.zeros(4, 2))
