"""Model weights on disk: NAME.safetensors (tensors only, never pickle) + NAME.json (metadata).

The JSON is the source of truth for the architecture (key "model", a UNetConfig dict); the tensor
names and shapes in the safetensors file must match that architecture exactly.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import torch
from safetensors import SafetensorError, safe_open
from safetensors.torch import load_file, save_file

from planners.diffusion.objective import PREDICTIONS, as_eps_model
from planners.diffusion.process import DiffusionSchedule, ScheduleConfig
from planners.diffusion.unet import UNet, UNetConfig
from simplan.errors import UserError
from simplan.limits import check_path, short

FORMAT = "simplan-diffusion-weights"
FORMAT_VERSION = 1
DEFAULT_DIR = Path(__file__).resolve().parent / "weights"


def shipped_or_path(path) -> Path:
    """A bare name that is no weights file here but a shipped model's ("v2") means the shipped one."""
    p = check_path(path, "weights")
    if len(p.parts) == 1 and not p.with_name(p.name + ".json").exists() and (DEFAULT_DIR / f"{p.name}.json").is_file():
        return DEFAULT_DIR / p.name
    return p


def _paths(path) -> tuple[Path, Path]:
    p = Path(path)
    if p.suffix in (".safetensors", ".json"):
        p = p.with_suffix("")
    return p.with_name(p.name + ".safetensors"), p.with_name(p.name + ".json")


def _atomic_write(path: Path, write) -> None:
    """write(tmp_path) then rename over path, so readers never see a half-written file."""
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    try:
        write(tmp)
        os.chmod(tmp, 0o644)  # safetensors creates 0600 files; weights are meant to be shared
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def atomic_save_tensors(path: Path, tensors: dict, metadata: dict | None = None) -> None:
    tensors = {k: v.detach().to("cpu").contiguous() for k, v in tensors.items()}
    _atomic_write(Path(path), lambda tmp: save_file(tensors, str(tmp), metadata=metadata))


def atomic_save_json(path: Path, obj: dict) -> None:
    text = json.dumps(obj, indent=2, sort_keys=True) + "\n"
    _atomic_write(Path(path), lambda tmp: tmp.write_text(text))


def save_weights(path, model: UNet, meta: dict | None = None) -> tuple[Path, Path]:
    """Write PATH.safetensors + PATH.json; meta gets the model config added under "model"."""
    st_path, json_path = _paths(path)
    st_path.parent.mkdir(parents=True, exist_ok=True)
    full = dict(meta or {})
    full.update(format=FORMAT, format_version=FORMAT_VERSION, model=model.config.to_dict())
    atomic_save_tensors(st_path, model.state_dict(), metadata={"format": FORMAT})
    atomic_save_json(json_path, full)
    return st_path, json_path


# Bounds on a weights record, checked before any network is built (a record is data, not trusted):
# the shipped model is dim 32 × (1, 2, 4), horizon 60, K 1000; the paper's dim 64.
_MODEL_BOUNDS = {"dim": (1, 512), "time_dim": (2, 4096), "horizon": (2, 1024), "kernel_size": (1, 31)}
_CHANNELS_MAX = 2048  # dim × largest multiplier: ~100 M parameters, well under 2 GiB of float32
_K_MAX = 100_000


def check_record(meta, where: str) -> dict:
    """One-line UserError for a record whose fields are missing, mistyped or absurd."""
    from simplan import fields, limits

    if not isinstance(meta, dict) or meta.get("format") != FORMAT or not isinstance(meta.get("model"), dict):
        raise UserError(f"{where} is not a {FORMAT} file")
    if meta.get("format_version") != FORMAT_VERSION:
        raise UserError(f"{where}: unsupported format_version {short(meta.get('format_version'))}")
    model = meta["model"]
    for key, (lo, hi) in _MODEL_BOUNDS.items():
        if key in model:
            fields.integer(model[key], f"{where}: model.{key}", lo, hi)
    if "transition_dim" in model:
        fields.integer(model["transition_dim"], f"{where}: model.transition_dim", 2, 2)
    mults = model.get("dim_mults", [1, 2, 4])
    if not isinstance(mults, list) or not 1 <= len(mults) <= 6:
        raise UserError(f"{where}: model.dim_mults must be a list of 1..6 whole numbers")
    mults = [fields.integer(m, f"{where}: model.dim_mults[{i}]", 1, 16) for i, m in enumerate(mults)]
    if model.get("dim", 32) * max(mults) > _CHANNELS_MAX:
        raise UserError(f"{where}: model.dim × max(dim_mults) > {_CHANNELS_MAX} channels")
    horizon = model.get("horizon", 60)
    if "horizon" in meta and meta["horizon"] != horizon:
        raise UserError(f"{where}: horizon {short(meta['horizon'])} differs from model.horizon {short(horizon)}")
    if "dt" in meta:
        fields.number(meta["dt"], f"{where}: dt", *limits.PLAN_DT_RANGE)
    if "scale_m" in meta:
        fields.number(meta["scale_m"], f"{where}: scale_m", 0.1, 10 * limits.ARENA_MAX)
    if meta.get("prediction", "eps") not in PREDICTIONS:
        raise UserError(f"{where}: prediction must be one of {', '.join(PREDICTIONS)}, got {short(meta['prediction'])}")
    sched = meta.get("schedule", {})
    fields.mapping(sched, f"{where}: schedule", {"K", "schedule"})
    if "K" in sched:
        fields.integer(sched["K"], f"{where}: schedule.K", 2, _K_MAX)
    return meta


def read_meta(path) -> dict:
    from simplan import limits

    _, json_path = _paths(shipped_or_path(path))
    if not json_path.is_file():
        raise UserError(f"weights metadata {short(json_path)} not found")
    if json_path.stat().st_size > limits.FILE_MAX_BYTES:
        raise UserError(f"weights metadata {short(json_path)} is larger than {limits.FILE_MAX_BYTES // 2**20} MiB")
    try:
        meta = json.loads(json_path.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError, RecursionError) as e:
        raise UserError(f"weights metadata {short(json_path)} is not valid JSON ({type(e).__name__})") from None
    return check_record(meta, short(json_path))


def load_weights(path, device: str | torch.device = "cpu") -> tuple[UNet, dict]:
    """Model in eval mode on `device`, and its metadata dict (path: PATH[.safetensors] or a shipped name). Weights whose record says they predict x0
    or v come wrapped so that the model returns ε, the quantity every sampler consumes."""
    path = shipped_or_path(path)
    st_path, json_path = _paths(path)
    if not st_path.is_file():
        raise UserError(f"weights file {short(st_path)} not found")
    meta = read_meta(path)
    model = UNet(UNetConfig.from_dict(meta["model"]))
    try:
        with safe_open(str(st_path), framework="pt") as f:  # the header only: shapes before any tensor
            shapes = {name: tuple(f.get_slice(name).get_shape()) for name in f.keys()}
        expected_shapes = {name: tuple(t.shape) for name, t in model.state_dict().items()}
        if shapes != expected_shapes:
            bad = sorted(set(shapes) ^ set(expected_shapes)) or sorted(
                n for n in shapes if shapes[n] != expected_shapes[n]
            )
            raise UserError(
                f"weights {short(st_path)} do not match the model config in {json_path.name}: "
                f"tensor {short(bad[0])} ({len(shapes)} tensors, the config needs {len(expected_shapes)})"
            )
        tensors = load_file(str(st_path))
    except UserError:
        raise
    except (SafetensorError, OSError, ValueError, RuntimeError) as e:
        msg = str(e).splitlines()[0] if str(e) else type(e).__name__
        raise UserError(f"weights file {short(st_path)} is unreadable (truncated or corrupt?): {msg}") from None
    expected = model.state_dict()
    missing = sorted(set(expected) - set(tensors))
    extra = sorted(set(tensors) - set(expected))
    if missing or extra:
        what = f"missing {missing[0]}" if missing else f"unexpected {extra[0]}"
        raise UserError(
            f"weights {st_path} do not match the model config in {json_path.name}: {what} "
            f"({len(missing)} missing, {len(extra)} unexpected tensors)"
        )
    for name, ref in expected.items():
        t = tensors[name]
        if t.shape != ref.shape or t.dtype != ref.dtype:
            raise UserError(
                f"weights {st_path}: tensor {name} is {t.dtype}{list(t.shape)}, "
                f"config expects {ref.dtype}{list(ref.shape)}"
            )
        if t.is_floating_point() and not torch.isfinite(t).all():
            raise UserError(f"weights {st_path}: tensor {name} has non-finite values")
    model.load_state_dict(tensors, strict=True)
    prediction = meta.get("prediction", "eps")
    if prediction != "eps":
        schedule = DiffusionSchedule(ScheduleConfig.from_dict(meta.get("schedule", {})), device)
        model = as_eps_model(model.to(device), schedule, prediction)
    return model.to(device).eval(), meta


def load_default(device: str | torch.device = "cpu") -> tuple[UNet, dict]:
    """The shipped weights, planners/diffusion/weights/default.{safetensors,json}."""
    st_path, json_path = _paths(DEFAULT_DIR / "default")
    if not st_path.is_file() or not json_path.is_file():
        raise UserError(
            f"shipped diffusion weights not found ({st_path.name}, {json_path.name} in {DEFAULT_DIR}); "
            "train them with 'simplan train' or pass a weights path"
        )
    return load_weights(st_path, device)
