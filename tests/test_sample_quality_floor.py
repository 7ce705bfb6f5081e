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


def test_one_step_roughness_is_the_data_for_an_exact_denoiser_and_the_noise_for_none():
    """An oracle ε-model gives back the data's own roughness at every k; a model that predicts no noise
    leaves the noisy input's roughness (scaled by 1/√ᾱ_k), which grows with k."""
    from planners.diffusion.process import DiffusionSchedule

    h = _held_out()
    rng = np.random.default_rng(0)
    x0 = torch.from_numpy(straight_lines(rng.uniform(2.0, 16.0, 64)))
    schedule = DiffusionSchedule()
    data = h.sample_stats(x0.numpy().astype(np.float64) * SCALE_M)["second_diff_m"]

    class Oracle:  # the true ε, recovered from the known clean data
        def __call__(self, xk, k):
            return schedule.eps_from_x0(xk, k, x0[: len(xk)])

    exact = h.one_step_roughness(Oracle(), schedule, x0, ks=(0, 50))
    assert abs(exact["one_step_second_diff_m_k0"] - data) < 1e-4 and exact["eps_mse_k50"] < 1e-6
    blind = h.one_step_roughness(lambda xk, k: torch.zeros_like(xk), schedule, x0, ks=(0, 50))
    assert blind["one_step_second_diff_m_k0"] > 20 * max(data, 1e-3)
    assert blind["one_step_second_diff_m_k50"] > 5 * blind["one_step_second_diff_m_k0"]
    assert 0.9 < blind["eps_mse_k0"] < 1.1  # predicting zeros: the ε variance itself
