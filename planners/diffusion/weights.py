"""Model weights on disk: NAME.safetensors (tensors only, never pickle) + NAME.json (metadata).

The JSON is the source of truth for the architecture (key "model", a UNetConfig dict); the tensor
names and shapes in the safetensors file must match that architecture exactly.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import torch
from safetensors import SafetensorError
from safetensors.torch import load_file, save_file

from planners.diffusion.unet import UNet, UNetConfig
from simplan.errors import UserError

FORMAT = "simplan-diffusion-weights"
FORMAT_VERSION = 1
DEFAULT_DIR = Path(__file__).resolve().parent / "weights"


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


def read_meta(path) -> dict:
    _, json_path = _paths(path)
    if not json_path.is_file():
        raise UserError(f"weights metadata {json_path} not found")
    try:
        meta = json.loads(json_path.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as e:
        raise UserError(f"weights metadata {json_path} is not valid JSON: {e}") from None
    if not isinstance(meta, dict) or meta.get("format") != FORMAT or not isinstance(meta.get("model"), dict):
        raise UserError(f"{json_path} is not a {FORMAT} file")
    if meta.get("format_version") != FORMAT_VERSION:
        raise UserError(f"{json_path}: unsupported format_version {meta.get('format_version')!r}")
    return meta


def load_weights(path, device: str | torch.device = "cpu") -> tuple[UNet, dict]:
    """Model in eval mode on `device`, and its metadata dict."""
    st_path, json_path = _paths(path)
    if not st_path.is_file():
        raise UserError(f"weights file {st_path} not found")
    meta = read_meta(path)
    model = UNet(UNetConfig.from_dict(meta["model"]))
    try:
        tensors = load_file(str(st_path))
    except (SafetensorError, OSError, ValueError, RuntimeError) as e:
        msg = str(e).splitlines()[0] if str(e) else type(e).__name__
        raise UserError(f"weights file {st_path} is unreadable (truncated or corrupt?): {msg}") from None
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
