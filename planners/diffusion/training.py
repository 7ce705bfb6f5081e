"""Train the ε-network on single-robot trajectories (paper Sec. V-A: Adam 1e-4, batch 128).

Reproducibility contract: every random draw (init, batch indices, k, ε) comes from seeded CPU
generators whose states are checkpointed, so a run resumed from a checkpoint is bit-identical to an
uninterrupted run with the same seed (on CPU; CUDA kernels themselves may be non-deterministic).
A kill loses at most the steps since the last checkpoint. Checkpoints are one safetensors file
(tensors + JSON metadata in its header), replaced atomically — never pickle.
"""

from __future__ import annotations

import copy
import hashlib
import json
import math
import sys
import time
from dataclasses import asdict, dataclass, field, fields, replace
from pathlib import Path

import numpy as np
import torch
from safetensors import SafetensorError, safe_open
from safetensors.torch import load_file
from tqdm.auto import tqdm

from planners.diffusion.objective import (
    AUGMENTS,
    PREDICTIONS,
    as_eps_model,
    augment,
    check_choice,
    training_loss,
)
from planners.diffusion.process import DiffusionSchedule, ScheduleConfig, sample_ddim
from planners.diffusion.training_plots import plot_loss, plot_samples
from planners.diffusion.unet import UNet, UNetConfig
from planners.diffusion.weights import atomic_save_tensors, load_weights, save_weights
from simplan.errors import UserError
from simplan.limits import check_path, short

SCALE_M = 10.0  # data frame: start at the origin, divided by 10 m
DT = 0.1
CHECKPOINT = "checkpoint.safetensors"
CHECKPOINT_FORMAT = "simplan-train-checkpoint"
# Fields that change the numbers a run produces; a resume must match them exactly.
RESULT_FIELDS = ("batch", "lr", "ema_decay", "ema_start", "grad_clip", "seed", "model", "schedule")
# Added later; a checkpoint without them was made with their defaults.
OPTION_FIELDS = (
    "augment",
    "prediction",
    "min_snr_gamma",
    "warmup_steps",
    "lr_decay_steps",
    "lr_min",
    "init_from",
)


@dataclass(frozen=True)
class TrainConfig:
    steps: int = 30_000
    batch: int = 128
    lr: float = 1e-4
    ema_decay: float = 0.995
    ema_start: int = 1000  # before this many steps the EMA just copies the weights (Diffuser)
    grad_clip: float = 1.0
    seed: int = 0
    checkpoint_every: int = 1000
    log_every: int = 100
    device: str = "cpu"
    model: UNetConfig = field(default_factory=UNetConfig)
    schedule: ScheduleConfig = field(default_factory=ScheduleConfig)
    preview_samples: int = 64  # samples.png
    preview_ddim_steps: int = 100
    augment: str = "none"  # none | d4 | rotate: random orthogonal map of each trajectory's local frame
    prediction: str = "eps"  # eps | x0 | v: the network's output (samplers always get ε, see objective.py)
    min_snr_gamma: float = 0.0  # > 0: min-SNR-γ loss weighting
    low_k_fraction: float = 0.0  # share of k drawn from U{0..low_k_max-1} (objective.training_loss)
    low_k_max: int = 100
    warmup_steps: int = 0  # linear lr warm-up from lr/warmup_steps to lr
    lr_decay_steps: int = 0  # > 0: cosine decay from lr to lr_min over this many steps, then lr_min
    lr_min: float = 0.0
    init_from: str | None = None  # weights (NAME or NAME.safetensors) to start from: fine-tuning

    def lr_at(self, step: int) -> float:
        """Learning rate for the update that makes step `step` + 1 (a pure function of the step)."""
        lr = self.lr
        if self.lr_decay_steps > 0:
            t = min(step, self.lr_decay_steps) / self.lr_decay_steps
            lr = self.lr_min + 0.5 * (self.lr - self.lr_min) * (1.0 + math.cos(math.pi * t))
        if step < self.warmup_steps:
            lr = lr * (step + 1) / self.warmup_steps
        return lr

    def to_dict(self) -> dict:
        d = asdict(self)
        d["model"], d["schedule"] = self.model.to_dict(), self.schedule.to_dict()
        return d

    @classmethod
    def from_dict(cls, d: dict) -> TrainConfig:
        d = {k: v for k, v in d.items() if k in {f.name for f in fields(cls)}}
        d["model"] = UNetConfig.from_dict(d.get("model", {}))
        d["schedule"] = ScheduleConfig.from_dict(d.get("schedule", {}))
        return cls(**d)

    @classmethod
    def paper(cls, **overrides) -> TrainConfig:
        """The paper's configuration: base dim 64 (~4.4 M params), 150k iterations."""
        return replace(cls(steps=150_000, model=UNetConfig(dim=64)), **overrides)

    def validate(self) -> None:
        for name in ("steps", "batch", "checkpoint_every", "log_every", "preview_ddim_steps"):
            v = getattr(self, name)
            if not isinstance(v, int) or v <= 0:
                raise UserError(f"{name.replace('_', '-')} must be a positive integer, got {v!r}")
        if not (self.lr > 0 and math.isfinite(self.lr)):
            raise UserError(f"lr must be positive, got {self.lr!r}")
        if not 0.0 <= self.ema_decay < 1.0:
            raise UserError(f"ema-decay must be in [0, 1), got {self.ema_decay!r}")
        for name in ("warmup_steps", "lr_decay_steps"):
            v = getattr(self, name)
            if not isinstance(v, int) or v < 0:
                raise UserError(f"{name.replace('_', '-')} must be a whole number >= 0, got {v!r}")
        if not 0.0 <= self.lr_min <= self.lr:
            raise UserError(f"lr-min must be in [0, lr], got {self.lr_min!r}")
        if not 0.0 <= self.low_k_fraction <= 1.0:
            raise UserError(f"low-k-fraction must be in [0, 1], got {self.low_k_fraction!r}")
        if not isinstance(self.low_k_max, int) or not 1 <= self.low_k_max <= self.schedule.K:
            raise UserError(
                f"low-k-max must be a whole number in 1..K ({self.schedule.K}), got {self.low_k_max!r}"
            )
        if not (self.min_snr_gamma >= 0 and math.isfinite(self.min_snr_gamma)):
            raise UserError(f"min-snr-gamma must be >= 0 (0: off), got {self.min_snr_gamma!r}")
        check_choice(self.augment, AUGMENTS, "augment")
        check_choice(self.prediction, PREDICTIONS, "prediction")
        if self.device.startswith("cuda") and not torch.cuda.is_available():
            raise UserError(f"device {self.device!r} requested but CUDA is not available")
        if self.device != "cpu" and not self.device.startswith("cuda"):
            raise UserError(f"device must be cpu or cuda, got {self.device!r}")


# ---- data ------------------------------------------------------------------------------------


def load_dataset(path, horizon: int) -> tuple[np.ndarray, str]:
    """trajectories (M, T, 2) float32 in the data frame, and the file's sha256."""
    p = check_path(path, "dataset")
    if not p.is_file():
        raise UserError(f"dataset {short(p)} not found")
    raw = p.read_bytes()
    try:
        with np.load(p, allow_pickle=False) as z:
            if "trajectories" not in z.files:
                raise UserError(f"dataset {p} has no 'trajectories' array (keys: {', '.join(z.files)})")
            x = z["trajectories"]
    except UserError:
        raise
    except Exception as e:  # zipfile / pickle-refusal / format errors all mean "not our .npz"
        raise UserError(f"dataset {p} is not a readable .npz file: {type(e).__name__}: {e}") from None
    if x.ndim != 3 or x.shape[1:] != (horizon, 2) or x.shape[0] == 0:
        raise UserError(f"dataset {p}: 'trajectories' must have shape (M>0, {horizon}, 2), got {x.shape}")
    if not np.issubdtype(x.dtype, np.floating):
        raise UserError(f"dataset {p}: 'trajectories' must be floating point, got {x.dtype}")
    x = x.astype(np.float32)
    if not np.isfinite(x).all():
        raise UserError(f"dataset {p}: 'trajectories' contains non-finite values")
    if np.abs(x[:, 0]).max() > 1e-4:
        raise UserError(f"dataset {p}: trajectories must start at the origin (normalised data frame)")
    if np.abs(x).max() > 10.0:  # > 100 m from the start in 6 s: not divided by 10 m
        raise UserError(
            f"dataset {p}: values up to {np.abs(x).max():.1f}; expected positions divided by 10 m"
        )
    return x, hashlib.sha256(raw).hexdigest()


# ---- state -----------------------------------------------------------------------------------


def _seeds(seed: int) -> tuple[int, int, int, int]:
    """Independent streams for init, batch indices, diffusion noise and augmentation (spawn keys 0-3:
    the first three are the same whether 3 or 4 are spawned)."""
    return tuple(int(s.generate_state(1, np.uint64)[0] >> 1) for s in np.random.SeedSequence(seed).spawn(4))


def _init_weights(cfg: TrainConfig) -> tuple[UNet | None, str | None]:
    """The network to fine-tune from (cfg.init_from) and its safetensors sha256."""
    if cfg.init_from is None:
        return None, None
    net, meta = load_weights(cfg.init_from)
    if UNetConfig.from_dict(meta["model"]) != cfg.model:
        raise UserError(f"init weights {cfg.init_from}: model {meta['model']} differs from the run's")
    if ScheduleConfig.from_dict(meta.get("schedule", {})) != cfg.schedule:
        raise UserError(f"init weights {cfg.init_from}: diffusion schedule differs from the run's")
    if meta.get("prediction", "eps") != cfg.prediction:
        raise UserError(
            f"init weights {cfg.init_from} predict {meta.get('prediction', 'eps')}, not {cfg.prediction}"
        )
    st_path = Path(cfg.init_from)
    st_path = (
        st_path if st_path.suffix == ".safetensors" else st_path.with_name(st_path.name + ".safetensors")
    )
    return net, hashlib.sha256(st_path.read_bytes()).hexdigest()


class _State:
    def __init__(self, cfg: TrainConfig):
        s_init, s_data, s_noise, s_aug = _seeds(cfg.seed)
        with torch.random.fork_rng(devices=[]):
            torch.manual_seed(s_init)
            self.model = UNet(cfg.model)
        init, self.init_sha256 = _init_weights(cfg)
        if init is not None:
            self.model.load_state_dict(init.state_dict())
        self.model.to(cfg.device)
        self.ema = copy.deepcopy(self.model).requires_grad_(False)
        self.opt = torch.optim.Adam(self.model.parameters(), lr=cfg.lr)
        self.g_data = torch.Generator().manual_seed(s_data)
        self.g_noise = torch.Generator().manual_seed(s_noise)
        self.g_aug = torch.Generator().manual_seed(s_aug)
        self.step = 0
        self.losses: list[float] = []
        self.wall = 0.0

    def tensors(self) -> dict:
        t = {f"model.{k}": v for k, v in self.model.state_dict().items()}
        t.update({f"ema.{k}": v for k, v in self.ema.state_dict().items()})
        for i, st in self.opt.state_dict()["state"].items():
            t.update({f"optim.{i}.{k}": torch.as_tensor(v) for k, v in st.items()})
        t["rng.data"], t["rng.noise"] = self.g_data.get_state(), self.g_noise.get_state()
        t["rng.aug"] = self.g_aug.get_state()
        t["loss_history"] = torch.tensor(self.losses, dtype=torch.float32)
        return t

    def load(self, t: dict) -> None:
        pick = lambda prefix: {k[len(prefix) :]: v for k, v in t.items() if k.startswith(prefix)}  # noqa: E731
        self.model.load_state_dict(pick("model."))
        self.ema.load_state_dict(pick("ema."))
        state: dict[int, dict] = {}
        for k, v in pick("optim.").items():
            i, name = k.split(".", 1)
            state.setdefault(int(i), {})[name] = v
        self.opt.load_state_dict({"state": state, "param_groups": self.opt.state_dict()["param_groups"]})
        self.g_data.set_state(t["rng.data"])
        self.g_noise.set_state(t["rng.noise"])
        if "rng.aug" in t:  # checkpoints from before augmentation never drew from it
            self.g_aug.set_state(t["rng.aug"])
        self.losses = t["loss_history"].tolist()

    @torch.no_grad()
    def update_ema(self, decay: float, start: int) -> None:
        for e, p in zip(self.ema.parameters(), self.model.parameters(), strict=True):
            if self.step < start:
                e.copy_(p)
            else:
                e.lerp_(p, 1.0 - decay)


def _save_checkpoint(path: Path, st: _State, cfg: TrainConfig, sha: str) -> None:
    meta = {"format": CHECKPOINT_FORMAT, "version": 1, "step": st.step, "config": cfg.to_dict()}
    meta.update(dataset_sha256=sha, wall_time_s=st.wall, init_sha256=st.init_sha256)
    atomic_save_tensors(path, st.tensors(), metadata={"json": json.dumps(meta)})


def _load_checkpoint(path: Path, st: _State, cfg: TrainConfig, sha: str) -> None:
    try:
        with safe_open(str(path), "pt") as f:
            meta = json.loads((f.metadata() or {})["json"])
        tensors = load_file(str(path))
    except (SafetensorError, OSError, KeyError, ValueError, RuntimeError) as e:
        raise UserError(f"checkpoint {path} is unreadable: {type(e).__name__}: {e}") from None
    if meta.get("format") != CHECKPOINT_FORMAT:
        raise UserError(f"{path} is not a training checkpoint")
    old = meta["config"]
    new = cfg.to_dict()
    defaults = TrainConfig().to_dict()
    diff = [k for k in RESULT_FIELDS if old.get(k) != new[k]]
    diff += [k for k in OPTION_FIELDS if old.get(k, defaults[k]) != new[k]]
    if diff:
        k = diff[0]
        raise UserError(
            f"checkpoint {path} was made with a different config: {k} {old.get(k)!r} != {new[k]!r}"
        )
    if meta["dataset_sha256"] != sha:
        raise UserError(f"checkpoint {path} was trained on a different dataset (sha256 differs)")
    if meta.get("init_sha256") != st.init_sha256:
        raise UserError(f"checkpoint {path} started from other init weights (sha256 differs)")
    if meta["step"] > cfg.steps:
        raise UserError(f"checkpoint {path} is at step {meta['step']}, past the requested {cfg.steps} steps")
    try:
        st.load(tensors)
    except (RuntimeError, KeyError, ValueError) as e:
        raise UserError(f"checkpoint {path} does not match the model: {str(e).splitlines()[0]}") from None
    st.step, st.wall = int(meta["step"]), float(meta["wall_time_s"])


# ---- outputs ---------------------------------------------------------------------------------


def _weights_meta(st: _State, cfg: TrainConfig, sha: str, complete: bool) -> dict:
    tail = st.losses[-100:]
    return {
        "schedule": cfg.schedule.to_dict(),
        "prediction": cfg.prediction,
        "init_sha256": st.init_sha256,
        "scale_m": SCALE_M,
        "horizon": cfg.model.horizon,
        "dt": DT,
        "dataset_sha256": sha,
        "steps_trained": st.step,
        "complete": complete,
        "final_loss": float(np.mean(tail)) if tail else None,
        "wall_time_s": round(st.wall, 3),
        "torch_version": torch.__version__,
        "train_config": cfg.to_dict(),
    }


def _write_outputs(out: Path, st: _State, cfg: TrainConfig, sha: str, schedule: DiffusionSchedule) -> dict:
    meta = _weights_meta(st, cfg, sha, complete=True)
    save_weights(out / "weights", st.ema, meta)
    plot_loss(st.losses, out / "loss.png")
    g = torch.Generator().manual_seed(_seeds(cfg.seed)[2] ^ 0x5A5A)  # not a training stream
    shape = (cfg.preview_samples, cfg.model.horizon, cfg.model.transition_dim)
    xs = sample_ddim(
        as_eps_model(st.ema.eval(), schedule, cfg.prediction), schedule, shape, cfg.preview_ddim_steps, g
    )
    title = f"{cfg.preview_samples} DDIM-{cfg.preview_ddim_steps} samples, EMA weights, step {st.step}"
    plot_samples(xs.cpu().numpy() * SCALE_M, out / "samples.png", title)
    return meta


# ---- the loop --------------------------------------------------------------------------------


def train(data_path, out_dir, config: TrainConfig | None = None, resume=False, progress=True, callback=None):
    """Train, checkpoint, and write weights.{safetensors,json}, loss.png, samples.png into out_dir.

    callback(step, loss) runs after every step (tests use it to simulate a kill). Returns the
    weights metadata dict.
    """
    cfg = config or TrainConfig()
    cfg.validate()
    data_np, sha = load_dataset(data_path, cfg.model.horizon)
    out = check_path(out_dir, "--out")
    if out.exists() and not out.is_dir():
        raise UserError(f"output {out} exists and is not a directory")
    ckpt = out / CHECKPOINT
    has_content = out.is_dir() and any(out.iterdir())
    if has_content and not resume:
        raise UserError(f"output directory {out} is not empty; pass --resume to continue it or pick another")
    if resume and has_content and not ckpt.is_file():
        raise UserError(f"cannot resume: no {CHECKPOINT} in {out}")
    out.mkdir(parents=True, exist_ok=True)

    dev = torch.device(cfg.device)
    st = _State(cfg)
    if resume and ckpt.is_file():
        _load_checkpoint(ckpt, st, cfg, sha)
    schedule = DiffusionSchedule(cfg.schedule, dev)
    data = torch.from_numpy(data_np).to(dev)
    st.model.train()

    tty = sys.stderr.isatty()
    bar = tqdm(
        total=cfg.steps,
        initial=st.step,
        unit="step",
        disable=not progress,
        mininterval=0.5 if tty else 30.0,  # keep logs of background runs short
        dynamic_ncols=True,
    )
    t0 = time.perf_counter()
    wall0 = st.wall
    try:
        while st.step < cfg.steps:
            idx = torch.randint(data.shape[0], (cfg.batch,), generator=st.g_data).to(dev)
            x0 = augment(data[idx], cfg.augment, st.g_aug)
            loss = training_loss(
                schedule,
                st.model,
                x0,
                st.g_noise,
                cfg.prediction,
                cfg.min_snr_gamma,
                cfg.low_k_fraction,
                cfg.low_k_max,
            )
            for group in st.opt.param_groups:
                group["lr"] = cfg.lr_at(st.step)
            st.opt.zero_grad(set_to_none=True)
            loss.backward()
            torch.nn.utils.clip_grad_norm_(st.model.parameters(), cfg.grad_clip)
            st.opt.step()
            st.step += 1
            st.update_ema(cfg.ema_decay, cfg.ema_start)
            lv = loss.item()
            if not math.isfinite(lv):
                raise UserError(
                    f"training diverged: loss {lv} at step {st.step}; lower --lr (now {cfg.lr:g})"
                )
            st.losses.append(lv)
            bar.update(1)
            if st.step % cfg.log_every == 0:
                bar.set_postfix(loss=f"{np.mean(st.losses[-cfg.log_every :]):.4f}", refresh=False)
            if st.step % cfg.checkpoint_every == 0 or st.step == cfg.steps:
                st.wall = wall0 + time.perf_counter() - t0
                _save_checkpoint(ckpt, st, cfg, sha)
                # usable weights even if the run is killed later
                save_weights(out / "weights", st.ema, _weights_meta(st, cfg, sha, complete=False))
            if callback is not None:
                callback(st.step, lv)
    finally:
        bar.close()
    st.wall = wall0 + time.perf_counter() - t0
    return _write_outputs(out, st, cfg, sha, schedule)
