"""3-D Hilbert-curve ordering, so that nearby indices are nearby in space."""

from __future__ import annotations

import numpy as np

#: Bits per axis of the Hilbert grid (2^10 = 1024 cells a side: < 0.3 mm at a 0.3 m workspace).
HILBERT_BITS = 10


def hilbert_index(cells: np.ndarray, bits: int = HILBERT_BITS) -> np.ndarray:
    """Hilbert distance of integer grid cells (Skilling's transpose algorithm).

    Args:
        cells: (N, 3) non-negative integers < 2**bits.
    Returns:
        (N,) int64 positions along the curve.
    """
    x = cells.astype(np.int64).T.copy()  # (3, N)
    n = 3
    m = 1 << (bits - 1)
    # Inverse undo of excess work
    q = m
    while q > 1:
        p = q - 1
        for i in range(n):
            hi = (x[i] & q) != 0
            x[0] = np.where(hi, x[0] ^ p, x[0])
            t = np.where(hi, 0, (x[0] ^ x[i]) & p)
            x[0] ^= t
            x[i] ^= t
        q >>= 1
    # Gray encode
    for i in range(1, n):
        x[i] ^= x[i - 1]
    t = np.zeros_like(x[0])
    q = m
    while q > 1:
        t = np.where((x[n - 1] & q) != 0, t ^ (q - 1), t)
        q >>= 1
    for i in range(n):
        x[i] ^= t
    # Interleave the transposed bits into one integer.
    h = np.zeros(x.shape[1], dtype=np.int64)
    for b in range(bits - 1, -1, -1):
        for i in range(n):
            h = (h << 1) | ((x[i] >> b) & 1)
    return h


def hilbert_order(points: np.ndarray, bits: int = HILBERT_BITS) -> np.ndarray:
    """Permutation that sorts (N, 3) points along a Hilbert curve over their bounding box."""
    lo = points.min(0)
    span = max(float((points.max(0) - lo).max()), 1e-12)
    cells = np.clip(((points - lo) / span * ((1 << bits) - 1)).round(), 0, (1 << bits) - 1).astype(np.int64)
    return np.argsort(hilbert_index(cells, bits), kind="stable")
