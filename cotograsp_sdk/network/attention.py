"""Attention building blocks: sinusoidal positions, Set Transformer MAB / SAB / PMA."""

from __future__ import annotations

import math

import torch
from torch import Tensor, nn


def sinusoidal_positions(n: int, dim: int) -> Tensor:
    """(n, dim) the Transformer's sin/cos encoding of indices 0..n-1 (Hilbert-ordered tokens)."""
    pos = torch.arange(n, dtype=torch.float32)[:, None]
    freq = torch.exp(torch.arange(0, dim, 2, dtype=torch.float32) * (-math.log(10000.0) / dim))
    pe = torch.zeros(n, dim)
    pe[:, 0::2] = torch.sin(pos * freq)
    pe[:, 1::2] = torch.cos(pos * freq)[:, : dim // 2]
    return pe


class MAB(nn.Module):
    """Multihead attention block (Lee et al., Set Transformer): Q attends to K."""

    def __init__(self, dim: int, heads: int):
        super().__init__()
        self.attn = nn.MultiheadAttention(dim, heads, batch_first=True)
        self.norm1 = nn.LayerNorm(dim)
        self.norm2 = nn.LayerNorm(dim)
        self.ff = nn.Sequential(nn.Linear(dim, 2 * dim), nn.GELU(), nn.Linear(2 * dim, dim))

    def forward(self, q: Tensor, kv: Tensor) -> Tensor:
        h = self.norm1(q + self.attn(q, kv, kv, need_weights=False)[0])
        return self.norm2(h + self.ff(h))


class SAB(nn.Module):
    def __init__(self, dim: int, heads: int):
        super().__init__()
        self.mab = MAB(dim, heads)

    def forward(self, x: Tensor) -> Tensor:
        return self.mab(x, x)


class PMA(nn.Module):
    """Pooling by multihead attention onto `seeds` learned queries."""

    def __init__(self, dim: int, heads: int, seeds: int = 1):
        super().__init__()
        self.seeds = nn.Parameter(torch.randn(1, seeds, dim) * 0.02)
        self.mab = MAB(dim, heads)

    def forward(self, x: Tensor) -> Tensor:
        return self.mab(self.seeds.expand(x.shape[0], -1, -1), x)
