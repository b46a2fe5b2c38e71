"""Reductions over each point's neighbours, written for a fast CPU backward.

Autograd's backward of "index the neighbours, then reduce" writes a (B, N, K, C) gradient
and scatters it back with an accumulating index_put, which was the largest single cost of a
CPU training step (benchmarks/results/train_speed.json). Both functions below have the same
values and gradients as their naive twins (the test oracles) but a backward that touches
only (B, N, C) elements.
"""

from __future__ import annotations

import torch
from torch import Tensor
from torch.nn import functional


def neighbour_max(x: Tensor, graph: Tensor) -> Tensor:
    """m[b, i, c] = max_j x[b, graph[b, i, j], c].

    Args: x (B, N, C); graph (B, N, K) long indices into N. Returns (B, N, C).
    The arg-max is found without autograd; the output is then one gather of x, whose
    backward is a (B, N, C) scatter-add. The gradient goes to one arg-max per (i, c), as
    `max(dim).values` sends it.
    """
    B, N, K = graph.shape
    with torch.no_grad():
        rows = (graph + torch.arange(B, device=graph.device)[:, None, None] * N).reshape(-1)
        # index_select: 3-4x faster than x[rows] for this many rows on CPU
        xj = torch.index_select(x.reshape(B * N, -1), 0, rows).view(B, N, K, -1)  # (B, N, K, C)
        source = graph.gather(2, first_argmax_over_neighbours(xj))  # (B, N, C) in 0..N-1
    return x.gather(1, source)


def first_argmax_over_neighbours(xj: Tensor) -> Tensor:
    """(B, N, K, C) -> (B, N, C) long: the first j in 0..K-1 where xj[b, i, j, c] is largest,
    as `xj.max(dim=2).indices` gives it. Found as the largest K - j over the j equal to the
    maximum: on CPU a max with indices over a strided dim took 1.7x as long as this (14-15 vs
    8.5-8.8 ms) and argmax 10x (B 16, N 512, K 8, C 64, 2 threads). NaNs (a diverged run)
    map to the last j, not out of range."""
    K = xj.shape[2]
    if K > 127:  # K - j must fit int8
        return xj.max(dim=2).indices
    descending = torch.arange(K, 0, -1, dtype=torch.int8, device=xj.device).view(1, 1, K, 1)
    is_max = (xj == xj.amax(dim=2, keepdim=True)).view(torch.int8)
    return (K - (is_max * descending).amax(dim=2).long()).clamp_(max=K - 1)


def neighbour_max_naive(x: Tensor, graph: Tensor) -> Tensor:
    """Readable twin of `neighbour_max` (test oracle)."""
    B, N, K = graph.shape
    xj = torch.gather(x, 1, graph.reshape(B, N * K, 1).expand(-1, -1, x.shape[-1])).view(B, N, K, -1)
    return xj.max(dim=2).values


def weighted_neighbour_sum(feats: Tensor, index: Tensor, weights: Tensor) -> Tensor:
    """u[b, w] = sum_j weights[b, w, j] feats[b, index[b, w, j]].

    Args: feats (B, N, F); index (B, W, k) long into N; weights (B, W, k), not differentiated
    (they come from fixed geometry). Returns (B, W, F). One embedding_bag over the flattened
    batch: its backward accumulates per bag instead of scattering a (B, W, k, F) tensor.
    """
    B, N, F = feats.shape
    W, k = index.shape[1:]
    flat = (index + torch.arange(B, device=index.device)[:, None, None] * N).reshape(B * W, k)
    u = functional.embedding_bag(flat, feats.reshape(B * N, F), per_sample_weights=weights.reshape(B * W, k).detach().to(feats.dtype),
                                 mode="sum")
    return u.view(B, W, F)


def weighted_neighbour_sum_naive(feats: Tensor, index: Tensor, weights: Tensor) -> Tensor:
    """Readable twin of `weighted_neighbour_sum` (test oracle)."""
    B, W, k = index.shape
    f = torch.gather(feats, 1, index.reshape(B, W * k, 1).expand(-1, -1, feats.shape[-1])).view(B, W, k, -1)
    return (f * weights.detach().unsqueeze(-1)).sum(2)
