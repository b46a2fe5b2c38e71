"""How well a grasp's own contacts balance: the test the found grasps are ranked by.

The physics check closes every finger near the object with about the same force along the
surface normal (physics/simulate.py); if those forces do not cancel, the object is pushed out
of the hand while it closes (the failure funnel's "lost contact while closing", a third to a
half of all strict attempts on the dev cells). Per hand part (each finger, the palm), the
deepest touching handprint point presses along the inward normal there:

    imbalance = |sum_parts n_part| / parts     0: the pushes cancel, 1: all push one way

On the dev iteration cells (Allegro, 77 found grasps), grasps with imbalance < 0.3 held under
`strict` twice as often as the rest (0.55 vs 0.27).

The imbalance ignores torques and friction. PartContacts.force_closure asks the full question of the
same contacts: can they resist any wrench with friction 0.6 (Ferrari-Canny)? It predicts
holding better (Shadow iteration grasps: 4 of 11 in force closure held under `strict`, 4 of 56
others; Allegro 23 of 34 vs 26 of 54), but ranking by it first (the rank_by_closure option)
changed nothing, as too few candidates are in force closure; it is recorded per grasp.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch
from torch import Tensor

from cotograsp_sdk.synthesis.force_closure import closure_quality, contact_wrenches
from cotograsp_sdk.tolerances import CLOSING_REACH_M
from cotograsp_sdk.zones import PART_ZONE_IDS

#: Per hand part, name order, its zone ids as a tensor (for torch.isin).
_PART_IDS = {part: torch.tensor(sorted(ids)) for part, ids in PART_ZONE_IDS.items()}

#: Friction of the per-part force-closure test: the strict protocol's 0.6, the grip it is meant to
#: predict. At 0.3 only 2 of 67 Shadow grasps were in force closure; at 1.0 it predicted less.
STABILITY_FRICTION_MU = 0.6


@dataclass
class PartContacts:
    """Per touching hand part (each finger, the palm) its deepest touching handprint point and
    the object's inward normal there: where the closing presses (one force per part)."""

    points: Tensor  # (K, 3) object centred frame, metres
    inward: Tensor  # (K, 3) unit normals into the object

    @staticmethod
    def of(points: Tensor, zone: Tensor, touching: Tensor, signed_distance: Tensor, gradient: Tensor) -> "PartContacts":
        """points (N, 3) the handprint in the object's centred frame (metres); zone (N,) its zone
        ids; touching (N,) bool, the contact rule's verdict; signed_distance (N,) the object's
        SDF there (metres, negative inside); gradient (N, 3) its outward gradient."""
        picked = []
        for ids in _PART_IDS.values():
            mine = touching & torch.isin(zone, ids)
            if mine.any():
                picked.append(int(torch.nonzero(mine).squeeze(1)[signed_distance[mine].argmin()]))
        idx = torch.tensor(picked, dtype=torch.long)
        return PartContacts(points[idx, :3], -torch.nn.functional.normalize(gradient[idx], dim=1))

    def imbalance(self) -> float:
        """The imbalance above (unitless, 0..1; 1.0 when fewer than two parts touch)."""
        if len(self.points) < 2:
            return 1.0
        return float(self.inward.sum(0).norm() / len(self.points))

    def force_closure(self, radius_m: float, mu: float = STABILITY_FRICTION_MU) -> float:
        """Ferrari-Canny quality with friction `mu`: the radius of the largest ball about the
        origin inside the hull of the unit contact wrenches (synthesis/force_closure.py; > 0 iff
        in force closure), -1.0 when they are not. radius_m scales the torques."""
        if len(self.points) < 2:
            return -1.0
        wrenches = contact_wrenches(self.points.detach().double().numpy(), self.inward.detach().double().numpy(),
                                    np.zeros(3), radius_m, mu=mu)
        return closure_quality(wrenches)


def fingers_in_reach(zone: Tensor, signed_distance: Tensor, reach_m: float = CLOSING_REACH_M) -> int:
    """How many fingers (hand parts but the palm) have a handprint point within reach_m of the
    object (zone (N,) the points' zone ids, signed_distance (N,) the object's SDF there, metres):
    the fingers the physics check's closing closes onto it. On the dev run (6f208b1... bea9cc4),
    grasps with four or more closing fingers held under `strict` 181 of 248 times (Allegro) and
    124 of 281 (Shadow), against 114 of 238 and 24 of 118 for the rest; within one topology too,
    in most."""
    near = signed_distance <= reach_m
    return sum(bool((near & torch.isin(zone, ids)).any()) for part, ids in _PART_IDS.items() if part != "palm")
