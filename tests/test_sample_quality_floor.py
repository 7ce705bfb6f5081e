"""The length-W1 noise floor of scripts/model/held_out.py: what the data generator itself scores."""

import importlib.util
import sys
from pathlib import Path

import numpy as np
import torch

from planners.diffusion.training import SCALE_M

ROOT = Path(__file__).resolve().parents[1]


def _held_out():
    sys.path.insert(0, str(ROOT / "scripts/model"))
    spec = importlib.util.spec_from_file_location("held_out", ROOT / "scripts/model/held_out.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def straight_lines(lengths_m):
    """(M, 60, 2) normalised trajectories: straight lines from the origin of the given lengths."""
    s = np.linspace(0.0, 1.0, 60)[None, :, None]
    return (s * np.stack([lengths_m, np.zeros_like(lengths_m)], -1)[:, None, :] / SCALE_M).astype(np.float32)


def test_the_floor_is_sampling_noise_and_shrinks_with_n(tmp_path):
    h = _held_out()
    rng = np.random.default_rng(0)
    held = torch.from_numpy(straight_lines(rng.uniform(2.0, 16.0, 1000)))
    np.savez(tmp_path / "same.npz", trajectories=straight_lines(rng.uniform(2.0, 16.0, 5000)))
    np.savez(tmp_path / "longer.npz", trajectories=straight_lines(rng.uniform(3.0, 17.0, 5000)))
    small = h.length_w1_floor(held, str(tmp_path / "same.npz"), 100)
    large = h.length_w1_floor(held, str(tmp_path / "same.npz"), 1000)
    # the same distribution: W1 of order sd / sqrt(n) (sd ≈ 4 m), falling with n
    assert 0.0 < large["mean"] < small["mean"] and large["mean"] < 0.5 and large["p95"] >= large["mean"]
    # a generator 1 m longer shows as ≈ 1 m, far above the floor
    shifted = h.length_w1_floor(held, str(tmp_path / "longer.npz"), 1000)
    assert abs(shifted["mean"] - 1.0) < 0.3
