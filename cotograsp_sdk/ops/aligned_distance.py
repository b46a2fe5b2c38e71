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

    Args:
        src: (..., N, 3) source points x (metres); src_normals: (..., N, 3) unit normals n_x.
        query: (..., M, 3) query points y, same frame.
    Returns:
        (..., N, M) aligned distances in metres.
    """
    diff = query.unsqueeze(-3) - src.unsqueeze(-2)  # (..., N, M, 3)
    d = diff.norm(dim=-1)
    cos = (diff * src_normals.unsqueeze(-2)).sum(-1) / (d + ALIGNED_EPS_M)
    return d * torch.exp(gamma * (1.0 - cos))
