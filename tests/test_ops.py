"""Pure geometric helpers against their naive twins and hand-checked cases."""

import numpy as np
import torch

from cotograsp_sdk.ops.hilbert import hilbert_index, hilbert_order
from cotograsp_sdk.ops.neighbour_reduce import (first_argmax_over_neighbours, neighbour_max, neighbour_max_naive,
                                                weighted_neighbour_sum, weighted_neighbour_sum_naive)
from cotograsp_sdk.ops.sampling import farthest_point_sampling, farthest_point_sampling_naive, voxel_downsample


def test_fps_matches_naive_oracle():
    pts = np.random.default_rng(0).normal(size=(300, 3)).astype(np.float32)
    fast = farthest_point_sampling(torch.from_numpy(pts), 40).numpy()
    np.testing.assert_array_equal(fast, farthest_point_sampling_naive(pts, 40))


def test_hilbert_curve_visits_a_full_grid_in_unit_steps():
    g = np.stack(np.meshgrid(*[np.arange(8)] * 3, indexing="ij"), -1).reshape(-1, 3)
    h = hilbert_index(g, bits=3)
    assert sorted(h.tolist()) == list(range(512))  # a bijection onto 0..511
    path = g[np.argsort(h)]
    assert (np.abs(np.diff(path, axis=0)).sum(1) == 1).all()  # each step moves to a face neighbour


def test_hilbert_order_is_a_permutation():
    pts = np.random.default_rng(1).uniform(size=(1000, 3))
    order = hilbert_order(pts)
    assert sorted(order.tolist()) == list(range(1000))


def test_voxel_downsample_keeps_one_point_per_voxel():
    pts = torch.tensor([[0.0001, 0, 0], [0.0009, 0.0005, 0], [0.0021, 0, 0], [0, 0, 0.0015]])
    out = voxel_downsample(pts, 0.001)
    assert len(out) == 3
    assert torch.equal(out[0], pts[0])


def _values_and_grad(fn, x, *args):
    x = x.clone().requires_grad_()
    out = fn(x, *args)
    (out * torch.linspace(-1, 1, out.numel()).view_as(out)).sum().backward()
    return out.detach(), x.grad


def test_neighbour_max_matches_naive_oracle_in_values_and_gradient():
    torch.manual_seed(0)
    x = torch.randn(3, 40, 7)
    graph = torch.randint(0, 40, (3, 40, 5))
    fast, g_fast = _values_and_grad(neighbour_max, x, graph)
    naive, g_naive = _values_and_grad(neighbour_max_naive, x, graph)
    assert torch.equal(fast, naive)
    torch.testing.assert_close(g_fast, g_naive)


def test_weighted_neighbour_sum_matches_naive_oracle_in_values_and_gradient():
    torch.manual_seed(1)
    feats = torch.randn(2, 30, 6)
    index = torch.randint(0, 30, (2, 50, 4))
    weights = torch.rand(2, 50, 4)
    fast, g_fast = _values_and_grad(weighted_neighbour_sum, feats, index, weights)
    naive, g_naive = _values_and_grad(weighted_neighbour_sum_naive, feats, index, weights)
    torch.testing.assert_close(fast, naive)
    torch.testing.assert_close(g_fast, g_naive)
    assert g_fast[0, index[0].flatten()].abs().sum() > 0 and g_fast[0].abs().sum() == g_fast[0, index[0].unique()].abs().sum()


def test_neighbour_max_sends_the_gradient_of_a_tie_to_the_first_neighbour_as_max_does():
    # integer features: many exact ties between different neighbours
    g = torch.Generator().manual_seed(5)
    x = torch.randint(0, 3, (2, 30, 6), generator=g).float()
    graph = torch.randint(0, 30, (2, 30, 8), generator=g)
    fast, g_fast = _values_and_grad(neighbour_max, x, graph)
    naive, g_naive = _values_and_grad(neighbour_max_naive, x, graph)
    assert torch.equal(fast, naive)
    assert torch.equal(g_fast, g_naive)


def test_first_argmax_over_neighbours_equals_max_indices():
    g = torch.Generator().manual_seed(6)
    for K in (1, 5, 8, 130):
        xj = torch.randint(0, 4, (2, 20, K, 7), generator=g).float()
        assert torch.equal(first_argmax_over_neighbours(xj), xj.max(dim=2).indices)
