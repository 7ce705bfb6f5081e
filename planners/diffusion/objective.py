"""Training-side choices that leave the samplers untouched: symmetry augmentation, the prediction
target (ε, x0 or v), min-SNR-γ loss weighting, and the wrapper that presents an x0- or v-network as
the ε-network every sampler consumes.

Defaults (no augmentation, ε target, no weighting) draw the same random numbers and evaluate the same
float32 expression as DiffusionSchedule.loss, so runs and weights made before these options exist are
reproduced bit for bit.
"""

from __future__ import annotations

import math

import torch

from planners.diffusion.process import DiffusionSchedule
from simplan.errors import UserError

PREDICTIONS = ("eps", "x0", "v")  # what the network outputs; a weights record's "prediction"
AUGMENTS = ("none", "d4", "rotate")

# D4 (the square world's own symmetry): exact cos/sin of the four quarter turns, no rounding error.
_QUARTER_COS = torch.tensor([1.0, 0.0, -1.0, 0.0])
_QUARTER_SIN = torch.tensor([0.0, 1.0, 0.0, -1.0])


def check_choice(value, choices, name: str) -> None:
    if value not in choices:
        raise UserError(f"{name} must be one of {', '.join(choices)}, got {value!r}")


def augment(x: torch.Tensor, mode: str, generator: torch.Generator) -> torch.Tensor:
    """Each trajectory (B, T, 2), start at the origin, turned by its own random element of O(2)
    ("rotate": any angle, mirrored with probability 1/2) or of D4 ("d4": quarter turns and mirrors).

    Planning is invariant under these maps of the start-centred frame: an orthogonal map keeps the start
    at the origin and every step length. "none" draws nothing, so the data stream is unchanged.
    """
    if mode == "none":
        return x
    b = x.shape[0]
    if mode == "rotate":
        theta = torch.rand(b, generator=generator, dtype=torch.float64) * (2 * math.pi)
        c, s = torch.cos(theta).float(), torch.sin(theta).float()
    elif mode == "d4":
        q = torch.randint(0, 4, (b,), generator=generator)
        c, s = _QUARTER_COS[q], _QUARTER_SIN[q]
    else:
        check_choice(mode, AUGMENTS, "augment")
    m = (torch.randint(0, 2, (b,), generator=generator) * 2 - 1).float()  # reflect y first: ±1
    rot = torch.stack([torch.stack([c, -s * m], -1), torch.stack([s, c * m], -1)], -2).to(x.device, x.dtype)
    return torch.einsum("bij,btj->bti", rot, x)


def snr(schedule: DiffusionSchedule, k: torch.Tensor) -> torch.Tensor:
    ab = schedule.alphas_cumprod[k]
    return ab / (1.0 - ab)


def target_weight(schedule, k, prediction: str, gamma: float) -> torch.Tensor:
    """Min-SNR-γ (Hang et al. 2023) per sample: the x0-MSE weight min(SNR, γ) expressed for the target's
    own MSE — ε: min(SNR, γ)/SNR, x0: min(SNR, γ), v: min(SNR, γ)/(SNR + 1)."""
    r = snr(schedule, k)
    w = torch.clamp(r, max=gamma)
    return {"eps": w / r, "x0": w, "v": w / (r + 1.0)}[prediction]


def training_loss(
    schedule: DiffusionSchedule,
    model,
    x0: torch.Tensor,
    generator: torch.Generator,
    prediction: str = "eps",
    min_snr_gamma: float = 0.0,
    low_k_fraction: float = 0.0,
    low_k_max: int = 100,
) -> torch.Tensor:
    """MSE of the network output against the chosen target, k ~ U{0..K-1}, waypoint 0 not diffused
    (as DiffusionSchedule.loss). min_snr_gamma > 0 weights each sample by min-SNR-γ.

    low_k_fraction > 0 draws that share of k from U{0..low_k_max-1} instead: more training on the
    low-noise levels, where the shipped network's x̂0 stays 5× rougher than the data (docs/training.md) and
    which decide how much jitter a sample keeps. Unlike min-SNR this changes the objective on purpose.
    """
    gdev = generator.device
    b = x0.shape[0]
    k = torch.randint(0, schedule.K, (b,), generator=generator, device=gdev)
    if low_k_fraction > 0:
        low = torch.rand(b, generator=generator, device=gdev) < low_k_fraction
        k = torch.where(low, torch.randint(0, low_k_max, (b,), generator=generator, device=gdev), k)
    k = k.to(x0.device)
    noise = torch.randn(x0.shape, generator=generator, device=gdev, dtype=torch.float32).to(x0.device)
    noise[:, 0] = 0.0
    x_k = schedule.q_sample(x0, k, noise)
    if prediction == "eps":
        target = noise
    elif prediction == "x0":
        target = x0
    else:
        check_choice(prediction, PREDICTIONS, "prediction")
        target = schedule._at(schedule.sqrt_ab, k, x0) * noise - schedule._at(schedule.sqrt_1mab, k, x0) * x0
    err = (model(x_k, k) - target) ** 2
    if min_snr_gamma <= 0:
        return torch.mean(err)
    w = target_weight(schedule, k, prediction, min_snr_gamma).to(err.device)
    return torch.mean(err.mean(dim=(1, 2)) * w)


class EpsFromPrediction(torch.nn.Module):
    """An x0- or v-predicting network seen as an ε-predictor: ε = (X_k/√ᾱ − x0)/√(1/ᾱ − 1) for x0,
    ε = √ᾱ v + √(1−ᾱ) X_k for v. Samplers and guidance then work unchanged."""

    def __init__(self, net: torch.nn.Module, schedule: DiffusionSchedule, prediction: str):
        super().__init__()
        check_choice(prediction, ("x0", "v"), "prediction of a wrapped network")
        self.net, self.schedule, self.prediction = net, schedule, prediction
        self.config = net.config

    def forward(self, x: torch.Tensor, k: torch.Tensor) -> torch.Tensor:
        out = self.net(x, k)
        s = self.schedule
        if self.prediction == "x0":
            return s.eps_from_x0(x, k, out)
        return s._at(s.sqrt_ab, k, x) * out + s._at(s.sqrt_1mab, k, x) * x


def as_eps_model(net: torch.nn.Module, schedule: DiffusionSchedule, prediction: str) -> torch.nn.Module:
    """The network itself for ε (bit-identical behaviour), else the converting wrapper."""
    check_choice(prediction, PREDICTIONS, "prediction")
    return net if prediction == "eps" else EpsFromPrediction(net, schedule, prediction)
