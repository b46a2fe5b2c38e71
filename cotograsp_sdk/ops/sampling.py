"""Farthest point sampling and voxel down-sampling (pure functions)."""

from __future__ import annotations

import numpy as np
import torch
from torch import Tensor


def farthest_point_sampling(points: Tensor, k: int, start: int = 0) -> Tensor:
    """Indices of `k` points chosen greedily, each the farthest from those chosen so far
    (exact FPS by the `fpsample` library: the same indices as the naive twin below, about 3x
    faster than the torch loop it replaced; benchmarks/results/libraries.json).

    Args:
        points: (N, 3) any frame/unit.
        k: number to keep (k <= N).
        start: index of the first point (deterministic).
    Returns:
        (k,) long indices into `points`, in selection order.
    """
    import fpsample

    n = points.shape[0]
    if k > n:
        raise ValueError(f"cannot pick {k} points out of {n}")
    idx = fpsample.fps_sampling(points.detach().cpu().numpy(), k, start_idx=start)
    return torch.from_numpy(idx.astype(np.int64))


def farthest_point_sampling_naive(points: np.ndarray, k: int, start: int = 0) -> np.ndarray:
    """Readable O(N k^2) twin of `farthest_point_sampling`, used as its test oracle."""
    chosen = [start]
    for _ in range(k - 1):
        d = np.min(((points[:, None, :] - points[chosen][None]) ** 2).sum(-1), axis=1)
        chosen.append(int(np.argmax(d)))
    return np.asarray(chosen)


def voxel_downsample(points: Tensor, voxel_m: float) -> Tensor:
    """One representative point (the first seen) per occupied cubic voxel.

    Args:
        points: (N, 3) metres.
        voxel_m: voxel edge in metres.
    Returns:
        (M, 3) with M <= N.
    """
    keys = torch.floor(points / voxel_m).to(torch.int64)
    keys = keys - keys.min(0).values
    dims = keys.max(0).values + 1
    flat = (keys[:, 0] * dims[1] + keys[:, 1]) * dims[2] + keys[:, 2]
    uniq, inverse = torch.unique(flat, return_inverse=True)
    first = torch.full((uniq.numel(),), points.shape[0], dtype=torch.long)
    first.scatter_reduce_(0, inverse, torch.arange(points.shape[0]), reduce="amin")
    return points[first]
