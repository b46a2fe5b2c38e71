"""Static-graph DGCNN point encoder (method.md 5.1).

The kNN graph (K on xyz) is built once and reused by every EdgeConv layer. Each layer
is one linear map of the edge feature [x_i, x_j - x_i] followed by LeakyReLU and a
max over neighbours. Since LeakyReLU is increasing, max_j act(W1 x_i + W2 (x_j - x_i))
= act((W1 - W2) x_i + max_j W2 x_j) exactly, so a layer costs per-point matmuls and a
max over gathered rows (ops/neighbour_reduce.py: its backward is a (B, N, C) scatter, not
a (B, N, K, C) one) instead of an (N, K, C) tensor of edge features.
"""

from __future__ import annotations

import torch
from torch import Tensor, nn

from cotograsp_sdk.ops.neighbour_reduce import neighbour_max


def knn_graph(xyz: Tensor, k: int) -> Tensor:
    """(B, N, k) indices of each point's k nearest neighbours (itself included), by xyz."""
    d = torch.cdist(xyz, xyz)
    return d.topk(k, dim=-1, largest=False).indices


class EdgeConv(nn.Module):
    def __init__(self, c_in: int, c_out: int):
        super().__init__()
        self.self_part = nn.Linear(c_in, c_out)  # (W1 - W2), with the bias
        self.neighbour_part = nn.Linear(c_in, c_out, bias=False)  # W2
        self.norm = nn.LayerNorm(c_out)

    def forward(self, x: Tensor, graph: Tensor) -> Tensor:
        """x: (B, N, C_in); graph: (B, N, K) -> (B, N, C_out)."""
        m = neighbour_max(self.neighbour_part(x), graph)  # (B, N, C_out)
        return self.norm(nn.functional.leaky_relu(self.self_part(x) + m, 0.2))


class PointEncoder(nn.Module):
    """(B, N, 6) xyz + normal -> (B, N, F_P) per-point features."""

    def __init__(self, edge_layers: tuple[int, ...], out_features: int, k: int):
        super().__init__()
        self.k = k
        # The first edge feature [x_i, x_j - x_i] of 6-d points is 12-d (Table 4).
        widths = [6, *edge_layers]
        self.layers = nn.ModuleList(EdgeConv(a, b) for a, b in zip(widths[:-1], widths[1:]))
        self.project = nn.Sequential(nn.Linear(sum(edge_layers), out_features), nn.LayerNorm(out_features))

    def forward(self, points: Tensor, graph: Tensor | None = None) -> Tensor:
        """points (B, N, 6); graph (B, N, K) from `knn_graph` when precomputed (training store)."""
        if graph is None:
            graph = knn_graph(points[..., :3], self.k)
        feats, x = [], points
        for layer in self.layers:
            x = layer(x, graph)
            feats.append(x)
        return self.project(torch.cat(feats, dim=-1))
