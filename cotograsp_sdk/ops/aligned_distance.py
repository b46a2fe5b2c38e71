"""Aligned distance (GenDexGrasp lineage, method.md section 4): small in front of a
surface along its normal, large behind it or to the side."""

from __future__ import annotations

import torch
from torch import Tensor

#: gamma of the aligned distance (paper Table 4).
ALIGNED_GAMMA = 2.0
#: Guards the cosine against a zero distance (metres).
ALIGNED_EPS_M = 1e-5


def aligned_distance(src: Tensor, src_normals: Tensor, query: Tensor, gamma: float = ALIGNED_GAMMA) -> Tensor:
    """D_raw = d exp(gamma (1 - cos)), d = |y - x|, cos = <y - x, n_x> / (d + eps).

    Computed with matmuls (|y - x|^2 = |y|^2 + |x|^2 - 2 x.y and <y - x, n> = y.n - x.n)
    instead of an (..., N, M, 3) difference tensor; `aligned_distance_naive` is the oracle.

    Args:
        src: (..., N, 3) source points x (metres); src_normals: (..., N, 3) unit normals n_x.
        query: (..., M, 3) query points y, same frame.
    Returns:
        (..., N, M) aligned distances in metres.
    """
    yT = query.transpose(-1, -2)
    d2 = (src * src).sum(-1, keepdim=True) + (query * query).sum(-1).unsqueeze(-2) - 2 * (src @ yT)
    d = d2.clamp_min(0).sqrt()
    along = src_normals @ yT - (src * src_normals).sum(-1, keepdim=True)
    cos = along / (d + ALIGNED_EPS_M)
    return d * torch.exp(gamma * (1.0 - cos))


def aligned_distance_naive(src: Tensor, src_normals: Tensor, query: Tensor, gamma: float = ALIGNED_GAMMA) -> Tensor:
    """Readable twin of `aligned_distance` (test oracle)."""
    diff = query.unsqueeze(-3) - src.unsqueeze(-2)  # (..., N, M, 3)
    d = diff.norm(dim=-1)
    cos = (diff * src_normals.unsqueeze(-2)).sum(-1) / (d + ALIGNED_EPS_M)
    return d * torch.exp(gamma * (1.0 - cos))
