"""How well a grasp's own contacts balance: the test the found grasps are ranked by.

The physics check closes every finger near the object with about the same force along the
surface normal (physics/simulate.py); if those forces do not cancel, the object is pushed out
of the hand while it closes (the failure funnel's "lost contact while closing", a third to a
half of all strict attempts on the dev cells). Per hand part (each finger, the palm), the
deepest touching handprint point presses along the inward normal there:

    imbalance = |sum_parts n_part| / parts     0: the pushes cancel, 1: all push one way

On the dev iteration cells (Allegro, 77 found grasps), grasps with imbalance < 0.3 held under
`strict` twice as often as the rest (0.55 vs 0.27).

The imbalance ignores torques and friction. part_force_closure asks the full question of the
same contacts: can they resist any wrench with friction 0.6 (Ferrari-Canny)? It predicts
holding better (Shadow iteration grasps: 4 of 11 in force closure held under `strict`, 4 of 56
others; Allegro 23 of 34 vs 26 of 54), but ranking by it first (the rank_by_closure option)
changed nothing, as too few candidates are in force closure; it is recorded per grasp.
"""

from __future__ import annotations

import numpy as np
import torch
from torch import Tensor

from cotograsp_sdk.synthesis.force_closure import contact_wrenches, ferrari_canny
from cotograsp_sdk.zones import ZONES

#: Friction of the per-part force-closure test: the strict protocol's 0.6, the grip it is meant to
#: predict. At 0.3 only 2 of 67 Shadow grasps were in force closure; at 1.0 it predicted less.
STABILITY_FRICTION_MU = 0.6


def part_contacts(zone: Tensor, touching: Tensor, signed_distance: Tensor, gradient: Tensor) -> Tensor:
    """Per touching hand part (each finger, the palm) the index of its deepest touching
    handprint point: where the closing presses (one force per finger). (K,) long.

    Args:
        zone: (N,) handprint zone ids.
        touching: (N,) bool, the contact rule's verdict per point.
        signed_distance: (N,) the object's SDF at the points (metres, negative inside).
        gradient: (N, 3) its gradient there (outward), object frame.
    """
    picked = []
    for part in sorted({p for _, p in ZONES.values()}):
        ids = torch.tensor([z for z, (_, p) in ZONES.items() if p == part])
        mine = touching & torch.isin(zone, ids)
        if mine.any():
            picked.append(int(torch.nonzero(mine).squeeze(1)[signed_distance[mine].argmin()]))
    return torch.tensor(picked, dtype=torch.long)


def contact_imbalance(zone: Tensor, touching: Tensor, signed_distance: Tensor, gradient: Tensor) -> float:
    """The imbalance above (unitless, 0..1; 1.0 when fewer than two parts touch); arguments
    as part_contacts."""
    picked = part_contacts(zone, touching, signed_distance, gradient)
    if len(picked) < 2:
        return 1.0
    normals = -torch.nn.functional.normalize(gradient[picked], dim=1)
    return float(normals.sum(0).norm() / len(picked))


def part_force_closure(points: Tensor, zone: Tensor, touching: Tensor, signed_distance: Tensor, gradient: Tensor,
                       radius_m: float, mu: float = STABILITY_FRICTION_MU) -> float:
    """Ferrari-Canny quality of the per-part contacts (part_contacts) with friction `mu`: the
    radius of the largest ball about the origin inside the hull of their unit contact wrenches
    (synthesis/force_closure.py; > 0 iff they are in force closure), -1.0 when they are not.
    points: (N, 3) the handprint in the object's centred frame (metres); radius_m scales torques."""
    picked = part_contacts(zone, touching, signed_distance, gradient)
    if len(picked) < 2:
        return -1.0
    normals = -torch.nn.functional.normalize(gradient[picked], dim=1)
    wrenches = contact_wrenches(points[picked].detach().double().numpy(), normals.detach().double().numpy(), np.zeros(3), radius_m, mu=mu)
    return ferrari_canny(wrenches)
