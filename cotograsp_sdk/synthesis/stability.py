"""How well a grasp's own contacts balance: the test the found grasps are ranked by.

The physics check closes every finger near the object with about the same force along the
surface normal (physics/simulate.py); if those forces do not cancel, the object is pushed out
of the hand while it closes (the failure funnel's "lost contact while closing", a third to a
half of all strict attempts on the dev cells). Per hand part (each finger, the palm), the
deepest touching handprint point presses along the inward normal there:

    imbalance = |sum_parts n_part| / parts     0: the pushes cancel, 1: all push one way

On the dev iteration cells (Allegro, 77 found grasps), grasps with imbalance < 0.3 held under
`strict` twice as often as the rest (0.55 vs 0.27).
"""

from __future__ import annotations

import torch
from torch import Tensor

from cotograsp_sdk.zones import ZONES


def contact_imbalance(zone: Tensor, touching: Tensor, signed_distance: Tensor, gradient: Tensor) -> float:
    """The imbalance above (unitless, 0..1; 1.0 when fewer than two parts touch).

    Args:
        zone: (N,) handprint zone ids.
        touching: (N,) bool, the contact rule's verdict per point.
        signed_distance: (N,) the object's SDF at the points (metres, negative inside).
        gradient: (N, 3) its gradient there (outward), object frame.
    """
    normals = []
    for part in sorted({p for _, p in ZONES.values()}):
        ids = torch.tensor([z for z, (_, p) in ZONES.items() if p == part])
        mine = touching & torch.isin(zone, ids)
        if mine.any():
            i = torch.nonzero(mine).squeeze(1)[signed_distance[mine].argmin()]
            normals.append(-torch.nn.functional.normalize(gradient[i], dim=0))
    if len(normals) < 2:
        return 1.0
    return float(torch.stack(normals).sum(0).norm() / len(normals))
