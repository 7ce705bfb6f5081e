"""The U-Net (shapes, size, config) and its weights file format."""

import json

import pytest
import torch
from safetensors.torch import load_file, save_file

from planners.diffusion import weights as weights_mod
from planners.diffusion.unet import UNet, UNetConfig, count_parameters
from planners.diffusion.weights import load_default, load_weights, save_weights
from simplan.errors import UserError

TINY = UNetConfig(dim=8, time_dim=32)


@pytest.fixture(scope="module")
def tiny():
    torch.manual_seed(0)
    return UNet(TINY).eval()


@pytest.mark.parametrize("batch", [1, 10])
def test_output_shape(tiny, batch):
    x = torch.randn(batch, 60, 2)
    k = torch.randint(0, 1000, (batch,))
    out = tiny(x, k)
    assert out.shape == (batch, 60, 2) and out.dtype == torch.float32
    assert torch.isfinite(out).all()


def test_timestep_is_used(tiny):
    x = torch.randn(2, 60, 2)
    assert not torch.allclose(tiny(x, torch.tensor([0, 0])), tiny(x, torch.tensor([999, 999])))


def test_bad_input_shape(tiny):
    with pytest.raises(ValueError):
        tiny(torch.randn(2, 2, 60), torch.tensor([0, 0]))


def test_paper_size():
    n = count_parameters(UNet(UNetConfig(dim=64)))
    assert 4.2e6 < n < 4.6e6, n


def test_config_roundtrip_and_validation():
    cfg = UNetConfig(dim=16, dim_mults=(1, 2, 4), time_dim=64)
    d = json.loads(json.dumps(cfg.to_dict()))
    assert UNetConfig.from_dict(d) == cfg
    with pytest.raises(UserError):
        UNetConfig(dim_mults=(1, 2, 4, 8))  # 60 is not divisible by 8
    with pytest.raises(UserError):
        UNetConfig(dim=12)  # GroupNorm(8)
    with pytest.raises(UserError):
        UNetConfig.from_dict({"dim": 16, "depth": 3})


def test_weights_roundtrip_bit_exact(tiny, tmp_path):
    save_weights(tmp_path / "w.safetensors", tiny, {"steps_trained": 7})
    model, meta = load_weights(tmp_path / "w.safetensors")
    assert meta["steps_trained"] == 7 and meta["model"] == TINY.to_dict()
    for (n1, a), (n2, b) in zip(tiny.state_dict().items(), model.state_dict().items(), strict=True):
        assert n1 == n2 and torch.equal(a, b)
    x, k = torch.randn(3, 60, 2), torch.tensor([1, 2, 3])
    assert torch.equal(tiny(x, k), model(x, k))


def test_weights_bad_files(tiny, tmp_path):
    st, js = save_weights(tmp_path / "w", tiny, {})
    data = st.read_bytes()
    (tmp_path / "trunc.safetensors").write_bytes(data[: len(data) // 2])
    (tmp_path / "trunc.json").write_text(js.read_text())
    with pytest.raises(UserError, match="unreadable"):
        load_weights(tmp_path / "trunc.safetensors")
    (tmp_path / "junk.safetensors").write_bytes(b"\xff" * 64)
    (tmp_path / "junk.json").write_text(js.read_text())
    with pytest.raises(UserError):
        load_weights(tmp_path / "junk.safetensors")

    (tmp_path / "nojson.safetensors").write_bytes(data)
    with pytest.raises(UserError, match="metadata"):
        load_weights(tmp_path / "nojson.safetensors")
    (tmp_path / "badjson.safetensors").write_bytes(data)
    (tmp_path / "badjson.json").write_text("{not json")
    with pytest.raises(UserError, match="JSON"):
        load_weights(tmp_path / "badjson.safetensors")

    meta = json.loads(js.read_text())
    meta["model"]["dim"] = 16  # config no longer matches the tensors
    (tmp_path / "w.json").write_text(json.dumps(meta))
    with pytest.raises(UserError, match="tensor"):
        load_weights(st)

    tensors = load_file(str(st))
    tensors.pop(next(iter(tensors)))
    save_file(tensors, str(tmp_path / "missing.safetensors"))
    (tmp_path / "missing.json").write_text(js.read_text())
    with pytest.raises(UserError, match="missing"):
        load_weights(tmp_path / "missing.safetensors")
    with pytest.raises(UserError, match="not found"):
        load_weights(tmp_path / "absent.safetensors")


def test_load_default_missing_is_user_error(tmp_path, monkeypatch):
    monkeypatch.setattr(weights_mod, "DEFAULT_DIR", tmp_path)
    with pytest.raises(UserError, match="shipped diffusion weights not found"):
        load_default()
