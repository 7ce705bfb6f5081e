"""Analytic SDFs against brute force: the distance to a densely sampled boundary, signed by containment."""

import math

import numpy as np
import pytest
import torch

from simplan.geometry import Box, Circle, ObstacleField, rasterize, segment_points


def _box_boundary(b: Box, n=4000):
    hx, hy = b.size[0] / 2, b.size[1] / 2
    s = np.linspace(-1, 1, n)
    local = np.concatenate(
        [
            np.stack([s * hx, np.full(n, hy)], 1),
            np.stack([s * hx, np.full(n, -hy)], 1),
            np.stack([np.full(n, hx), s * hy], 1),
            np.stack([np.full(n, -hx), s * hy], 1),
        ]
    )
    c, si = math.cos(b.yaw), math.sin(b.yaw)
    rot = np.array([[c, -si], [si, c]])
    return local @ rot.T + np.asarray(b.center)


def _inside_box(b: Box, p):
    c, si = math.cos(b.yaw), math.sin(b.yaw)
    rel = p - np.asarray(b.center)
    lx, ly = c * rel[:, 0] + si * rel[:, 1], -si * rel[:, 0] + c * rel[:, 1]
    return (np.abs(lx) <= b.size[0] / 2) & (np.abs(ly) <= b.size[1] / 2)


@pytest.mark.parametrize("yaw", [0.0, 0.4, -1.2])
def test_box_sdf_matches_brute_force(yaw):
    b = Box((0.5, -0.3), (1.6, 0.7), yaw)
    rng = np.random.default_rng(1)
    p = rng.uniform(-2.5, 2.5, size=(300, 2))
    bnd = _box_boundary(b)
    dist = np.linalg.norm(p[:, None] - bnd[None], axis=-1).min(1)
    expected = np.where(_inside_box(b, p), -dist, dist)
    got = ObstacleField([b]).sdf(p)
    np.testing.assert_allclose(got, expected, atol=2e-3)


def test_circle_and_union():
    f = ObstacleField([Circle((0, 0), 1.0), Circle((3, 0), 0.5)])
    np.testing.assert_allclose(f.sdf(np.array([[0, 0], [2, 0], [3, 1], [5, 0]])), [-1, 0.5, 0.5, 1.5])
    assert np.isinf(ObstacleField([]).sdf(np.zeros((3, 2)))).all()


def test_torch_sdf_equals_numpy_and_has_finite_gradients():
    f = ObstacleField([Circle((0, 0), 1.0), Box((2, 1), (1, 2), 0.3), Box((-2, -2), (0.5, 0.5), 0.0)])
    rng = np.random.default_rng(0)
    p = rng.uniform(-3, 3, size=(7, 11, 2))
    p[0, 0] = [-2.25, -2.25]  # exactly on a box corner
    pt = torch.tensor(p, dtype=torch.float64, requires_grad=True)
    d = f.sdf_torch(pt)
    np.testing.assert_allclose(d.detach().numpy(), f.sdf(p), atol=1e-5)
    d.sum().backward()
    assert torch.isfinite(pt.grad).all()
    # outside a circle the gradient is the unit radial direction
    q = torch.tensor([[3.0, 4.0]], dtype=torch.float64, requires_grad=True)
    ObstacleField([Circle((0, 0), 1.0)]).sdf_torch(q).sum().backward()
    np.testing.assert_allclose(q.grad.numpy(), [[0.6, 0.8]], atol=1e-9)


def test_rasterize_grid_layout():
    f = ObstacleField([Circle((1.0, 0.5), 0.3)])
    g = rasterize(f, (0, 0), (2, 1), 0.05)
    assert g.values.shape == (21, 41)
    row, col = g.world_to_cell(np.array([1.0, 0.5]))
    assert g.values[row, col] == pytest.approx(-0.3)
    np.testing.assert_allclose(g.cell_to_world(np.array([row, col])), [1.0, 0.5])


def test_segment_points_spacing_and_endpoints():
    path = np.array([[0, 0], [1, 0], [1, 0.5]])
    pts = segment_points(path, max_step=0.1)
    assert np.allclose(pts[0], path[0]) and np.allclose(pts[-1], path[-1])
    assert np.linalg.norm(np.diff(pts, axis=0), axis=1).max() <= 0.1 + 1e-12


def test_per_obstacle_distances_and_normals_match_the_field_sdf_and_its_gradient():
    field = ObstacleField([Circle((1.0, 0.0), 0.5), Box((-1.0, 0.5), (0.6, 1.2), 0.4), Box((2, 2), (1, 1))])
    pts = np.random.default_rng(0).uniform(-3, 4, (400, 2))
    dist, grad = field.distances_and_normals(pts)
    assert np.allclose(dist.min(axis=1), field.sdf(pts), atol=1e-12)
    assert np.allclose(np.linalg.norm(grad, axis=-1), 1.0)
    eps = 1e-6
    k = np.arange(len(pts))
    m = dist.argmin(axis=1)
    for axis in (0, 1):
        step = np.zeros(2)
        step[axis] = eps
        num = (
            field.distances_and_normals(pts + step)[0][k, m]
            - field.distances_and_normals(pts - step)[0][k, m]
        ) / (2 * eps)
        assert np.median(np.abs(num - grad[k, m, axis])) < 1e-6  # away from the medial axis


def test_distances_each_is_the_diagonal_of_the_per_obstacle_distances():
    field = ObstacleField([Circle((0.5, -1.0), 0.4), Box((1.0, 2.0), (1.2, 0.5), 0.7), Box((-2.0, 0.0), (0.3, 2.0), -0.2)])
    rng = np.random.default_rng(3)
    pts = rng.uniform(-3, 3, (50, len(field), 2))  # point m is asked about obstacle m only
    each = field.distances_each(pts)
    full = np.stack([field.distances_and_normals(pts[:, m])[0][:, m] for m in range(len(field))], axis=1)
    assert each.shape == (50, len(field))
    np.testing.assert_allclose(each, full, atol=1e-12)
    np.testing.assert_allclose(field.sdf(pts[:, 1]), field.distances_and_normals(pts[:, 1])[0].min(1), atol=1e-12)
