"""Workspace projection (method.md 5.2, Eq. 5): point features -> workspace tokens.

F_W[j] = (1/k) sum_{i in kNN_aligned(w_j)} f_i exp(-D_raw(p_i, w_j) / length), deliberately
not normalised by the weight sum, so workspace points far from any input surface fade to 0.
"""

from __future__ import annotations

import torch
from torch import Tensor, nn

from cotograsp_sdk.ops.aligned_knn import aligned_knn
from cotograsp_sdk.ops.neighbour_reduce import weighted_neighbour_sum


class WorkspaceProjection(nn.Module):
    def __init__(self, k: int, gamma: float, length_m: float, candidates: int | None = None):
        super().__init__()
        self.k, self.gamma, self.length_m, self.candidates = k, gamma, length_m, candidates

    def neighbours(self, points: Tensor, workspace: Tensor) -> tuple[Tensor, Tensor]:
        """Aligned distances (B, W, k) metres and indices (B, W, k) into the N input points."""
        with torch.no_grad():
            return aligned_knn(points[..., :3], points[..., 3:], workspace, self.k, self.gamma, self.candidates)

    def forward(self, points: Tensor, feats: Tensor, workspace: Tensor,
                neighbours: tuple[Tensor, Tensor] | None = None) -> Tensor:
        """points: (B, N, 6) xyz + normal, palm frame, metres; feats: (B, N, F);
        workspace: (W, 3) palm frame; neighbours: `neighbours(points, workspace)` when
        precomputed (training store) -> (B, W, F)."""
        D, idx = neighbours if neighbours is not None else self.neighbours(points, workspace)
        weights = torch.exp(-D / self.length_m) / self.k  # (B, W, k)
        return weighted_neighbour_sum(feats, idx, weights)
