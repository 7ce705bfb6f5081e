"""Equivalences the faster timing relies on: each fast path gives what the plain computation gives."""

import numpy as np
import pytest

from simplan.plan import segment_distances
from simplan.timing import proof


def _brute(pos):
    i, j = np.triu_indices(pos.shape[0], 1)
    return float(segment_distances(pos[i, :-1], pos[i, 1:], pos[j, :-1], pos[j, 1:]).min())


def _walks(seed, n=40, s=300, scale=0.03, spread=4.0):
    rng = np.random.default_rng(seed)
    return np.cumsum(rng.normal(scale=scale, size=(n, s, 2)), axis=1) + rng.uniform(-spread, spread, (n, 1, 2))


@pytest.mark.parametrize("seed", range(4))
def test_swept_min_distance_k_d_tree_path_equals_all_pairs_and_brute_force(monkeypatch, seed):
    """The k-d tree path (large teams) and the all-pairs path return the same float, and it is the
    brute-force minimum over every sample interval; also for a team that collides (minimum 0) and for
    two robots passing each other between two coarse samples."""
    cases = [_walks(seed), _walks(seed, spread=1.0)]
    t = np.linspace(0.0, 1.0, 101)[:, None]
    a = np.array([-3.0, 0.0]) + t * np.array([6.0, 0.0])
    b = np.array([0.0, -3.0]) + (t - 0.005) * np.array([0.0, 6.0])  # passes a between two samples
    cases.append(np.concatenate([np.stack([a, b]), _walks(seed, n=10, s=101) + 20.0]))
    crossing = np.linspace(-1.0, 1.0, 41)[:, None] * np.array([1.0, 0.0])
    cases.append(np.stack([crossing, -crossing, crossing[::-1] + [0.0, 3.0]]))  # two meet at the origin
    for pos in cases:
        monkeypatch.setattr(proof, "TREE_ABOVE", 10**12)
        dense = proof.swept_min_distance(pos)
        monkeypatch.setattr(proof, "TREE_ABOVE", 0)
        tree = proof.swept_min_distance(pos)
        assert tree == dense
        assert dense == pytest.approx(_brute(pos), abs=1e-12)
    assert proof.swept_min_distance(cases[-1]) == 0.0
