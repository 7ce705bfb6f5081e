"""The Gaussian diffusion process (paper Sec. IV-B and Appendix), kept apart from the network.

Indexing: k runs over 0 … K-1 (array index, as in Diffuser/DDPM code); index k is the paper's
step k+1, so X at index k has ᾱ_k = alphas_cumprod[k] and "k = -1" means the clean data (ᾱ = 1).

Schedule: "cosine" (Nichol & Dhariwal 2021, s = 0.008, β clipped at 0.999) is the default because
Diffuser, whose U-Net and recipe the paper follows, uses it; the linear DDPM schedule
(1e-4 … 0.02) destroys the low-dimensional, small-scale (|x| ≲ 0.6) trajectory signal within the
first few hundred steps, wasting most of K and of the DDIM step budget. "linear" is kept for
comparison.

Every function is pure: tensors in, tensors out, float32, on the device of the inputs.
The guided sampler composes the same pieces (predict_x0 → guide → posterior / ddim_step).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields

import numpy as np
import torch

from simplan.errors import UserError

SCHEDULES = ("cosine", "linear")


@dataclass(frozen=True)
class ScheduleConfig:
    K: int = 1000
    schedule: str = "cosine"

    def __post_init__(self):
        if self.schedule not in SCHEDULES:
            raise UserError(f"schedule must be one of {', '.join(SCHEDULES)}, got {self.schedule!r}")
        if not isinstance(self.K, int) or self.K < 2:
            raise UserError(f"diffusion steps K must be an integer >= 2, got {self.K!r}")

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, d: dict) -> ScheduleConfig:
        if not isinstance(d, dict) or set(d) - {f.name for f in fields(cls)}:
            raise UserError(f"bad schedule config: {d!r}")
        return cls(**d)


def make_betas(config: ScheduleConfig) -> np.ndarray:
    """β_1 … β_K in float64."""
    K = config.K
    if config.schedule == "linear":
        # Ho et al.: 1e-4 … 0.02 for K = 1000; other K rescaled (Nichol & Dhariwal) to keep ᾱ_K about the same.
        scale = 1000.0 / K
        return np.linspace(scale * 1e-4, scale * 0.02, K, dtype=np.float64)
    s = 0.008
    t = np.arange(K + 1, dtype=np.float64) / K
    f = np.cos((t + s) / (1 + s) * math.pi / 2) ** 2
    ab = f / f[0]
    return np.clip(1.0 - ab[1:] / ab[:-1], 0.0, 0.999)


class DiffusionSchedule:
    """Precomputed float32 coefficient tables (computed in float64, then rounded once)."""

    def __init__(self, config: ScheduleConfig | None = None, device: str | torch.device = "cpu"):
        self.config = config or ScheduleConfig()
        self.K = self.config.K
        betas = make_betas(self.config)
        alphas = 1.0 - betas
        ab = np.cumprod(alphas)
        ab_prev = np.concatenate([[1.0], ab[:-1]])
        post_var = betas * (1.0 - ab_prev) / (1.0 - ab)
        # post_var[0] = 0 (the last step is deterministic); its log is clipped to the next value
        # as in Ho et al., so log_variance stays finite.
        post_logvar = np.log(np.concatenate([post_var[1:2], post_var[1:]]))
        table = {
            "betas": betas,
            "alphas": alphas,
            "alphas_cumprod": ab,
            "alphas_cumprod_prev": ab_prev,
            "sqrt_ab": np.sqrt(ab),
            "sqrt_1mab": np.sqrt(1.0 - ab),
            "sqrt_recip_ab": np.sqrt(1.0 / ab),
            "sqrt_recipm1_ab": np.sqrt(1.0 / ab - 1.0),
            "post_var": post_var,
            "post_logvar": post_logvar,
            "post_c0": betas * np.sqrt(ab_prev) / (1.0 - ab),
            "post_ck": (1.0 - ab_prev) * np.sqrt(alphas) / (1.0 - ab),
            # Index shifted by one so that k = -1 (clean data) reads ᾱ = 1.
            "ab_ext": np.concatenate([[1.0], ab]),
            "sqrt_ab_ext": np.sqrt(np.concatenate([[1.0], ab])),
            "sqrt_1mab_ext": np.sqrt(1.0 - np.concatenate([[1.0], ab])),
        }
        for name, v in table.items():
            setattr(self, name, torch.as_tensor(v, dtype=torch.float32, device=device))

    # ---- helpers ---------------------------------------------------------------------------

    def _at(self, table: torch.Tensor, k, x: torch.Tensor) -> torch.Tensor:
        """table[k] shaped to broadcast against x (B, ...); k is an int or a (B,) tensor."""
        k = torch.as_tensor(k, device=table.device, dtype=torch.long)
        v = table[k].to(x.device)
        return v.reshape(v.shape + (1,) * (x.dim() - v.dim()))

    def _ext(self, table: torch.Tensor, k, x: torch.Tensor) -> torch.Tensor:
        """Like _at for the shifted tables, where k = -1 is allowed."""
        return self._at(table, torch.as_tensor(k, dtype=torch.long) + 1, x)

    # ---- forward process -------------------------------------------------------------------

    def q_sample(self, x0: torch.Tensor, k, noise: torch.Tensor) -> torch.Tensor:
        """X_k = √ᾱ_k X_0 + √(1-ᾱ_k) ε."""
        return self._at(self.sqrt_ab, k, x0) * x0 + self._at(self.sqrt_1mab, k, x0) * noise

    def predict_x0(self, x_k: torch.Tensor, k, eps: torch.Tensor) -> torch.Tensor:
        """X̂_0 = (X_k − √(1-ᾱ_k) ε) / √ᾱ_k (paper eq. x0_prediction)."""
        return self._at(self.sqrt_recip_ab, k, x_k) * x_k - self._at(self.sqrt_recipm1_ab, k, x_k) * eps

    def eps_from_x0(self, x_k: torch.Tensor, k, x0: torch.Tensor) -> torch.Tensor:
        """The ε that makes predict_x0 return x0 (used after guiding x̂0)."""
        return (self._at(self.sqrt_recip_ab, k, x_k) * x_k - x0) / self._at(self.sqrt_recipm1_ab, k, x_k)

    # ---- reverse steps ---------------------------------------------------------------------

    def posterior(self, x0: torch.Tensor, x_k: torch.Tensor, k):
        """q(X_{k-1} | X_k, X_0) = N(mean, variance): returns (mean, variance, log_variance_clipped)."""
        mean = self._at(self.post_c0, k, x_k) * x0 + self._at(self.post_ck, k, x_k) * x_k
        return mean, self._at(self.post_var, k, x_k), self._at(self.post_logvar, k, x_k)

    def ddpm_step(self, x_k: torch.Tensor, k, x0: torch.Tensor, noise: torch.Tensor) -> torch.Tensor:
        """Sample X_{k-1} from the plug-in posterior; no noise is added at k = 0."""
        mean, _, logvar = self.posterior(x0, x_k, k)
        nonzero = (torch.as_tensor(k, device=x_k.device) > 0).to(x_k.dtype)
        nonzero = nonzero.reshape(nonzero.shape + (1,) * (x_k.dim() - nonzero.dim()))
        return mean + nonzero * torch.exp(0.5 * logvar) * noise

    def ddim_timesteps(self, n_steps: int) -> list[int]:
        """n_steps distinct indices from K-1 down to 0, evenly spread (both ends included)."""
        if not 1 <= n_steps <= self.K:
            raise UserError(f"DDIM steps must be in 1..{self.K}, got {n_steps}")
        if n_steps == 1:
            return [self.K - 1]
        ts = np.round(np.linspace(self.K - 1, 0, n_steps)).astype(int)
        return [int(t) for t in ts]

    def ddim_step(self, x_k, k, k_prev, x0, eps, eta: float = 0.0, noise=None) -> torch.Tensor:
        """DDIM (Song et al. 2021) from k to k_prev < k (k_prev = -1: to the clean data).

        X_prev = √ᾱ_prev x0 + √(1-ᾱ_prev-σ²) ε + σ z, σ = η √((1-ᾱ_prev)/(1-ᾱ_k) (1-ᾱ_k/ᾱ_prev)).
        """
        # With η = 0 this is the same float32 expression as q_sample(x0, k_prev, eps), bit for bit.
        out = self._ext(self.sqrt_ab_ext, k_prev, x_k) * x0
        if eta > 0:
            if noise is None:
                raise ValueError("ddim_step with eta > 0 needs noise")
            ab, ab_prev = self._ext(self.ab_ext, k, x_k), self._ext(self.ab_ext, k_prev, x_k)
            sigma = eta * ((1 - ab_prev) / (1 - ab) * (1 - ab / ab_prev)).clamp(min=0).sqrt()
            return out + (1 - ab_prev - sigma**2).clamp(min=0).sqrt() * eps + sigma * noise
        return out + self._ext(self.sqrt_1mab_ext, k_prev, x_k) * eps

    # ---- training objective ----------------------------------------------------------------

    def loss(self, model, x0: torch.Tensor, generator: torch.Generator, pin_start: bool = True):
        """ε-prediction MSE, k ~ U{0..K-1}. Random draws come from `generator` (any device) so the
        sequence is reproducible and independent of where the model runs.

        pin_start: waypoint 0 is not diffused (its noise is zero), so X_k[:, 0] = X_0[:, 0] = origin,
        which is exactly what the samplers feed the network after pinning the start.
        """
        gdev = generator.device
        k = torch.randint(0, self.K, (x0.shape[0],), generator=generator, device=gdev).to(x0.device)
        noise = torch.randn(x0.shape, generator=generator, device=gdev, dtype=torch.float32).to(x0.device)
        if pin_start:
            noise[:, 0] = 0.0
        x_k = self.q_sample(x0, k, noise)
        return torch.mean((model(x_k, k) - noise) ** 2)


# ---- unconditional samplers ----------------------------------------------------------------


def pin_start(x: torch.Tensor) -> torch.Tensor:
    """Every trajectory starts at the origin of the data frame."""
    x = x.clone()
    x[:, 0] = 0.0
    return x


def _model_x0(model, schedule, x, k, clip_x0):
    kk = torch.full((x.shape[0],), k, dtype=torch.long, device=x.device)
    x0 = schedule.predict_x0(x, k, model(x, kk))
    if clip_x0 is not None:
        x0 = x0.clamp(-clip_x0, clip_x0)
    return pin_start(x0)


@torch.no_grad()
def sample_ddpm(model, schedule: DiffusionSchedule, shape, generator: torch.Generator, clip_x0=1.0):
    """Ancestral sampling over all K steps. clip_x0 bounds x̂0 (data lie well inside ±1)."""
    dev = next(model.parameters()).device
    gdev = generator.device
    x = pin_start(torch.randn(shape, generator=generator, device=gdev).to(dev))
    for k in range(schedule.K - 1, -1, -1):
        x0 = _model_x0(model, schedule, x, k, clip_x0)
        z = torch.randn(shape, generator=generator, device=gdev).to(dev)
        x = pin_start(schedule.ddpm_step(x, k, x0, z))
    return x


@torch.no_grad()
def sample_ddim(
    model,
    schedule: DiffusionSchedule,
    shape,
    n_steps: int,
    generator: torch.Generator,
    eta=0.0,
    clip_x0=1.0,
    final_average: int = 0,
):
    """DDIM sampling; ε is recomputed from the clipped, pinned x̂0 (as the guided sampler does).
    final_average = M > 0 ends with averaged_last_step (M more network calls)."""
    dev = next(model.parameters()).device
    gdev = generator.device
    ts = schedule.ddim_timesteps(n_steps)
    x = pin_start(torch.randn(shape, generator=generator, device=gdev).to(dev))
    for i, k in enumerate(ts):
        k_prev = ts[i + 1] if i + 1 < len(ts) else -1
        x0 = _model_x0(model, schedule, x, k, clip_x0)
        eps = schedule.eps_from_x0(x, k, x0)
        z = torch.randn(shape, generator=generator, device=gdev).to(dev) if eta > 0 else None
        x = pin_start(schedule.ddim_step(x, k, k_prev, x0, eps, eta=eta, noise=z))
    if final_average > 0:
        x = averaged_last_step(model, schedule, x, final_average, generator, clip_x0)
    return x


@torch.no_grad()
def averaged_last_step(model, schedule: DiffusionSchedule, x0, m: int, generator: torch.Generator, clip_x0=1.0):
    """The mean of m one-step denoisings of x0 re-noised to the lowest level (k = 0, fresh ε each).
    Every sampler ends with one such step, and what the network leaves of that step's noise is most of a
    sample's roughness (scripts/model/held_out.py one_step_roughness); averaging m of them shrinks the
    part of it that changes with ε, like a corrector step at the last noise level. Uses nothing but the
    network (no smoothing of its own); an exact denoiser returns x0 unchanged."""
    gdev = generator.device
    acc = torch.zeros_like(x0)
    for _ in range(m):
        noise = pin_start(torch.randn(x0.shape, generator=generator, device=gdev).to(x0.device))
        acc += _model_x0(model, schedule, schedule.q_sample(x0, 0, noise), 0, clip_x0)
    return pin_start(acc / m)
