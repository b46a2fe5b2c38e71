"""Rotation matrices of axis-angle vectors in closed form (Rodrigues), with its naive twin.

The optimiser's pose refinement turns its (B, 3) rotation parameter into a matrix every
step. `torch.linalg.matrix_exp` of the skew matrix gave the same values but cost about a
tenth of an optimiser step (forward and backward, Allegro mug, 12 rows); the closed form is a
dozen small element-wise ops.
"""

from __future__ import annotations

import torch
from torch import Tensor

#: Below this squared angle (rad^2) the coefficients are read from their Taylor series: the
#: closed forms divide by the angle, and the refinement starts at exactly zero rotation, where
#: their gradient would be 0/0. At 1e-4 rad^2 (0.01 rad) the series' first omitted term is
#: below 1e-13, far under float32's resolution.
SERIES_BELOW_RAD2 = 1e-4


def axis_angle_matrix(w: Tensor) -> Tensor:
    """(B, 3) axis-angle vectors (radians: direction the axis, norm the angle) -> (B, 3, 3)
    rotation matrices, R = I + a K + b K^2 with K the cross-product matrix of w,
    a = sin(t) / t and b = (1 - cos(t)) / t^2 (t = |w|). Differentiable at w = 0."""
    t2 = (w * w).sum(-1)  # (B,) squared angle
    small = t2 < SERIES_BELOW_RAD2
    t2_safe = torch.where(small, torch.ones_like(t2), t2)
    t = t2_safe.sqrt()
    a = torch.where(small, 1 - t2 / 6 + t2 * t2 / 120, torch.sin(t) / t)
    b = torch.where(small, 0.5 - t2 / 24 + t2 * t2 / 720, (1 - torch.cos(t)) / t2_safe)
    x, y, z = w.unbind(-1)
    zero = torch.zeros_like(x)
    K = torch.stack([zero, -z, y, z, zero, -x, -y, x, zero], -1).view(-1, 3, 3)
    # K^2 = w w^T - t^2 I
    eye = torch.eye(3, dtype=w.dtype, device=w.device)
    return (1 - b * t2)[:, None, None] * eye + a[:, None, None] * K + b[:, None, None] * (w[:, :, None] * w[:, None, :])


def axis_angle_matrix_naive(w: Tensor) -> Tensor:
    """The test oracle: the matrix exponential of the cross-product matrix of w (B, 3)."""
    K = torch.zeros(len(w), 3, 3, dtype=w.dtype, device=w.device)
    K[:, 0, 1], K[:, 0, 2], K[:, 1, 2] = -w[:, 2], w[:, 1], -w[:, 0]
    return torch.linalg.matrix_exp(K - K.transpose(1, 2))
