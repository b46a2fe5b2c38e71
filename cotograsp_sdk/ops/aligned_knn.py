"""k nearest source points of each query by aligned distance, searched among the Euclidean
nearest: the aligned distance d exp(gamma (1 - cos)) is never below the Euclidean distance d
(cos <= 1), so a point far away in space is never near in aligned distance. Computing the
full (B, M, N) aligned matrix costs a dozen memory passes over it (0.2 s for 16 x 1024 x 512
on 2 cores); one cdist + top-k + the formula on the candidates costs about 0.04 s."""

from __future__ import annotations

import torch
from torch import Tensor

from cotograsp_sdk.ops.aligned_distance import ALIGNED_EPS_M, ALIGNED_GAMMA, aligned_distance


def aligned_knn(src: Tensor, src_normals: Tensor, query: Tensor, k: int, gamma: float = ALIGNED_GAMMA,
                candidates: int | None = None) -> tuple[Tensor, Tensor]:
    """Args:
        src: (B, N, 3) source points (metres); src_normals: (B, N, 3) unit normals;
        query: (M, 3) or (B, M, 3) query points, same frame; k: neighbours per query;
        candidates: Euclidean-nearest source points searched per query (None or >= N: all).
    Returns:
        distances (B, M, k) aligned, metres, ascending; indices (B, M, k) into N.
    """
    B, N = src.shape[:2]
    q = query.expand(B, -1, -1) if query.dim() == 2 else query
    if candidates is None or candidates >= N:
        return aligned_knn_naive(src, src_normals, q, k, gamma)
    cand = torch.cdist(q, src).topk(candidates, dim=-1, largest=False).indices  # (B, M, c)
    M, c = cand.shape[1:]
    flat = cand.reshape(B, M * c, 1).expand(-1, -1, 3)
    x = torch.gather(src, 1, flat).view(B, M, c, 3)
    n = torch.gather(src_normals, 1, flat).view(B, M, c, 3)
    diff = q[:, :, None] - x
    d = diff.norm(dim=-1)
    cos = (diff * n).sum(-1) / (d + ALIGNED_EPS_M)
    D, j = (d * torch.exp(gamma * (1.0 - cos))).topk(k, dim=-1, largest=False)
    return D, cand.gather(-1, j)


def aligned_knn_naive(src: Tensor, src_normals: Tensor, query: Tensor, k: int, gamma: float = ALIGNED_GAMMA) -> tuple[Tensor, Tensor]:
    """Exact twin over every source point (test oracle, and the path when candidates >= N)."""
    q = query.expand(src.shape[0], -1, -1) if query.dim() == 2 else query
    D = aligned_distance(src, src_normals, q, gamma).transpose(1, 2)  # (B, M, N)
    return D.topk(k, dim=-1, largest=False)
