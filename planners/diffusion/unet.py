"""1D temporal U-Net ε-network (Diffuser-style, Janner et al. 2022), without task conditioning.

Input and output are (B, T, 2) trajectories in the normalised data frame; internally the waypoint
axis is the convolution axis (B, 2, T). Three stages with dim_mults (1, 2, 4) halve T twice
(60 → 30 → 15); a fourth stage would need T divisible by 8, which 60 is not.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields

import torch
from torch import nn

from simplan.errors import UserError

GROUPS = 8  # GroupNorm groups, as in Diffuser: every channel count must be a multiple of it


@dataclass(frozen=True)
class UNetConfig:
    dim: int = 32  # base channels: 64 = paper (~4.4 M params), 32 = CPU default
    dim_mults: tuple[int, ...] = (1, 2, 4)
    time_dim: int = 256  # width of the timestep embedding injected into every residual block
    horizon: int = 60  # T waypoints
    transition_dim: int = 2  # (x, y)
    kernel_size: int = 5

    def __post_init__(self):
        object.__setattr__(self, "dim_mults", tuple(int(m) for m in self.dim_mults))
        if self.dim <= 0 or self.dim % GROUPS:
            raise UserError(f"model dim must be a positive multiple of {GROUPS}, got {self.dim}")
        if not self.dim_mults or min(self.dim_mults) <= 0:
            raise UserError(f"model dim_mults must be positive integers, got {list(self.dim_mults)}")
        if self.time_dim <= 0 or self.time_dim % 2:
            raise UserError(f"model time_dim must be a positive even integer, got {self.time_dim}")
        if self.kernel_size <= 0 or self.kernel_size % 2 == 0:
            raise UserError(f"model kernel_size must be odd, got {self.kernel_size}")
        if self.transition_dim <= 0:
            raise UserError(f"model transition_dim must be positive, got {self.transition_dim}")
        factor = 2 ** (len(self.dim_mults) - 1)
        if self.horizon <= 0 or self.horizon % factor:
            raise UserError(
                f"horizon {self.horizon} is not divisible by {factor} ({len(self.dim_mults)} U-Net stages)"
            )

    def to_dict(self) -> dict:
        d = asdict(self)
        d["dim_mults"] = list(self.dim_mults)
        return d

    @classmethod
    def from_dict(cls, d: dict) -> UNetConfig:
        if not isinstance(d, dict):
            raise UserError("model config must be a mapping")
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(d) - known)
        if unknown:
            raise UserError(f"unknown model config field(s): {', '.join(unknown)}")
        try:
            return cls(**d)
        except TypeError as e:
            raise UserError(f"bad model config: {e}") from None


class SinusoidalEmbedding(nn.Module):
    """Transformer-style sin/cos features of the (integer) diffusion step."""

    def __init__(self, dim: int):
        super().__init__()
        self.dim = dim

    def forward(self, k: torch.Tensor) -> torch.Tensor:
        half = self.dim // 2
        freqs = torch.exp(torch.arange(half, device=k.device) * (-math.log(10000.0) / max(half - 1, 1)))
        args = k.float()[:, None] * freqs[None, :]
        return torch.cat([args.sin(), args.cos()], dim=-1)


class ConvBlock(nn.Sequential):
    """Conv1d → GroupNorm → Mish; 'same' padding keeps the waypoint count."""

    def __init__(self, c_in: int, c_out: int, kernel_size: int):
        super().__init__(
            nn.Conv1d(c_in, c_out, kernel_size, padding=kernel_size // 2),
            nn.GroupNorm(GROUPS, c_out),
            nn.Mish(),
        )


class ResidualBlock(nn.Module):
    """Two conv blocks; the timestep embedding is added as a per-channel bias after the first."""

    def __init__(self, c_in: int, c_out: int, time_dim: int, kernel_size: int):
        super().__init__()
        self.block1 = ConvBlock(c_in, c_out, kernel_size)
        self.block2 = ConvBlock(c_out, c_out, kernel_size)
        self.time_mlp = nn.Sequential(nn.Mish(), nn.Linear(time_dim, c_out))
        self.residual = nn.Conv1d(c_in, c_out, 1) if c_in != c_out else nn.Identity()

    def forward(self, x: torch.Tensor, t: torch.Tensor) -> torch.Tensor:
        h = self.block1(x) + self.time_mlp(t)[:, :, None]
        return self.block2(h) + self.residual(x)


class UNet(nn.Module):
    """ε_θ(X_k, k): (B, T, 2) float, (B,) long → (B, T, 2)."""

    def __init__(self, config: UNetConfig | None = None):
        super().__init__()
        cfg = config or UNetConfig()
        self.config = cfg
        ks, td = cfg.kernel_size, cfg.time_dim
        chans = [cfg.transition_dim] + [cfg.dim * m for m in cfg.dim_mults]
        pairs = list(zip(chans[:-1], chans[1:], strict=True))
        n = len(pairs)

        self.time_mlp = nn.Sequential(
            SinusoidalEmbedding(cfg.dim),
            nn.Linear(cfg.dim, td),
            nn.Mish(),
            nn.Linear(td, td),
        )
        self.downs = nn.ModuleList()
        for i, (c_in, c_out) in enumerate(pairs):
            last = i == n - 1
            self.downs.append(
                nn.ModuleList(
                    [
                        ResidualBlock(c_in, c_out, td, ks),
                        ResidualBlock(c_out, c_out, td, ks),
                        nn.Conv1d(c_out, c_out, 3, stride=2, padding=1) if not last else nn.Identity(),
                    ]
                )
            )
        mid = chans[-1]
        self.mid1 = ResidualBlock(mid, mid, td, ks)
        self.mid2 = ResidualBlock(mid, mid, td, ks)
        self.ups = nn.ModuleList()
        # Decoder mirrors the encoder except the input stage; its input concatenates the skip.
        for c_in, c_out in reversed(pairs[1:]):
            self.ups.append(
                nn.ModuleList(
                    [
                        ResidualBlock(c_out * 2, c_in, td, ks),
                        ResidualBlock(c_in, c_in, td, ks),
                        nn.ConvTranspose1d(c_in, c_in, 4, stride=2, padding=1),  # exactly doubles T
                    ]
                )
            )
        self.final = nn.Sequential(ConvBlock(cfg.dim, cfg.dim, ks), nn.Conv1d(cfg.dim, cfg.transition_dim, 1))

    def forward(self, x: torch.Tensor, k: torch.Tensor) -> torch.Tensor:
        # fully convolutional: any T the stages can halve works (trained at config.horizon; longer
        # horizons keep the learned waypoint-to-waypoint structure for tasks longer than one window)
        factor = 2 ** (len(self.config.dim_mults) - 1)
        if x.dim() != 3 or x.shape[2] != self.config.transition_dim or x.shape[1] % factor:
            raise ValueError(
                f"expected x of shape (B, T, {self.config.transition_dim}) with T divisible by {factor}, "
                f"got {tuple(x.shape)}"
            )
        if k.dim() == 0:
            k = k.expand(x.shape[0])
        t = self.time_mlp(k)
        h = x.transpose(1, 2)
        skips = []
        for res1, res2, down in self.downs:
            h = res2(res1(h, t), t)
            skips.append(h)
            h = down(h)
        h = self.mid2(self.mid1(h, t), t)
        for res1, res2, up in self.ups:
            h = torch.cat([h, skips.pop()], dim=1)
            h = up(res2(res1(h, t), t))
        return self.final(h).transpose(1, 2)


def count_parameters(model: nn.Module) -> int:
    return sum(p.numel() for p in model.parameters())
