"""Workspace projection (method.md 5.2, Eq. 5): point features -> workspace tokens.

F_W[j] = (1/k) sum_{i in kNN_aligned(w_j)} f_i exp(-D_raw(p_i, w_j) / length), deliberately
not normalised by the weight sum, so workspace points far from any input surface fade to 0.
"""

from __future__ import annotations

import torch
from torch import Tensor, nn

from cotograsp_sdk.ops.aligned_distance import aligned_distance


class WorkspaceProjection(nn.Module):
    def __init__(self, k: int, gamma: float, length_m: float):
        super().__init__()
        self.k, self.gamma, self.length_m = k, gamma, length_m

    def forward(self, points: Tensor, feats: Tensor, workspace: Tensor) -> Tensor:
        """points: (B, N, 6) xyz + normal, palm frame, metres; feats: (B, N, F);
        workspace: (W, 3) palm frame -> (B, W, F)."""
        with torch.no_grad():
            D = aligned_distance(points[..., :3], points[..., 3:], workspace.expand(points.shape[0], -1, -1), self.gamma)
            D, idx = D.transpose(1, 2).contiguous().topk(self.k, dim=-1, largest=False)  # (B, W, k)
        weights = torch.exp(-D / self.length_m)  # (B, W, k)
        B, W, k = idx.shape
        f = torch.gather(feats, 1, idx.reshape(B, W * k, 1).expand(B, W * k, feats.shape[-1])).view(B, W, k, -1)
        return (f * weights.unsqueeze(-1)).sum(2) / self.k
