"""Energy optimisation of the joints (seed section D, Eq. 15-19), batched over grasps.

Everything is in the palm frame; the object enters through its SDF, queried after moving
hand points into the object's centred frame with T_object_palm.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch
from torch import Tensor

from cotograsp_sdk.embodiment.schema import PALM_ZONE_IDS
from cotograsp_sdk.hand import Hand
from cotograsp_sdk.objects.geometry import ObjectGeometry

#: Repulsion margin of inactive hand points from the object (paper: 5 mm).
REPULSION_MARGIN_M = 0.005
#: Adam step on the joints (authors' code: 0.05 rad).
OPT_LEARNING_RATE = 0.05
#: Iterations (authors' code: 75); E_spen and E_rep switch on after this fraction.
OPT_ITERATIONS = 75
LATE_TERMS_AFTER = 1 / 3
#: Stop early when the total energy improved less than this (relative) over 10 iterations.
CONVERGENCE_RTOL = 1e-3
#: The optimiser uses every k-th handprint point (2048 -> 512: ~8 mm spacing, every zone
#: keeps points); measured 4x faster per iteration than the full handprint.
HANDPRINT_STRIDE = 4


@dataclass
class ContactTargets:
    """Predicted contact points per grasp, padded: points (B, M, 3) palm frame, zone (B, M), mask (B, M)."""

    points: Tensor
    zone: Tensor
    mask: Tensor

    @staticmethod
    def from_lists(items: list[dict[int, Tensor]]) -> "ContactTargets":
        M = max(1, max(sum(len(v) for z, v in d.items() if z not in PALM_ZONE_IDS) for d in items))
        B = len(items)
        pts, zone, mask = torch.zeros(B, M, 3), torch.zeros(B, M, dtype=torch.long), torch.zeros(B, M, dtype=torch.bool)
        for b, d in enumerate(items):
            k = 0
            for z, v in sorted(d.items()):
                if z in PALM_ZONE_IDS:  # the palm does not move with q: not a distance target
                    continue
                pts[b, k:k + len(v)], zone[b, k:k + len(v)], mask[b, k:k + len(v)] = v, z, True
                k += len(v)
        return ContactTargets(pts, zone, mask)


class GraspEnergy:
    def __init__(self, hand: Hand, geometry: ObjectGeometry):
        self.hand, self.geo = hand, geometry
        self.handprint = hand.handprint.subset(HANDPRINT_STRIDE)
        w = hand.spec.energy_weights
        self.w = {"dist": w.dist, "pen": w.pen, "spen": w.spen, "joint": w.joint, "rep": w.rep}
        self.tau = hand.spec.self_collision.spen_margin_m
        col = hand.collision
        self.pairs = col.pairs
        self.link_idx = col.link_idx
        self.link_centre = col.points.mean(1)  # (G, 3) link-frame centroids of the collision samples

    def terms(self, q: Tensor, T_object_palm: Tensor, targets: ContactTargets, active_zones: Tensor,
              late: bool) -> dict[str, Tensor]:
        """q (B, D); T_object_palm (B, 4, 4); active_zones (B, 23) bool. Returns (B,) per term."""
        hand = self.hand
        T = hand.model.link_transforms(q)
        H = self.handprint.from_transforms(T)[..., :3]  # (B, N, 3) palm frame
        zone = self.handprint.zone
        # E_dist: each predicted point to the nearest handprint point of its own zone, squared.
        d2 = torch.cdist(targets.points, H).pow(2)  # (B, M, N)
        same = targets.zone[..., None] == zone[None, None]
        dist = torch.where(same, d2, torch.full_like(d2, 1e3)).amin(-1)
        e_dist = (dist * targets.mask).sum(-1)
        # Object SDF at every hand point (object frame).
        Ho = H @ T_object_palm[:, :3, :3].transpose(1, 2) + T_object_palm[:, None, :3, 3]
        sdf = self.geo.signed_distance(Ho)  # (B, N)
        e_pen = torch.relu(-sdf).sum(-1)
        limits = torch.relu(q - hand.model.upper).pow(2).sum(-1) + torch.relu(hand.model.lower - q).pow(2).sum(-1)
        out = {"dist": e_dist, "pen": e_pen, "joint": limits}
        if late:
            c = (T[:, self.link_idx, :3, :3] @ self.link_centre[None, :, :, None]).squeeze(-1) + T[:, self.link_idx, :3, 3]
            gap = (c[:, self.pairs[:, 0]] - c[:, self.pairs[:, 1]]).norm(dim=-1)
            out["spen"] = torch.relu(self.tau - gap).pow(2).sum(-1)
            inactive = ~active_zones[:, zone]  # (B, N)
            out["rep"] = (torch.relu(REPULSION_MARGIN_M - sdf) * inactive).sum(-1)
        else:
            zero = torch.zeros_like(e_dist)
            out["spen"], out["rep"] = zero, zero
        return out

    def total(self, terms: dict[str, Tensor]) -> Tensor:
        return sum(self.w[k] * v for k, v in terms.items())

    def optimise(self, q0: Tensor, T_object_palm: Tensor, targets: ContactTargets, active_zones: Tensor,
                 iterations: int = OPT_ITERATIONS) -> tuple[Tensor, dict[str, Tensor], int]:
        """Adam on q from q0 (B, D). Returns q, final terms (B,), iterations run."""
        q = q0.clone().requires_grad_(True)
        opt = torch.optim.Adam([q], lr=OPT_LEARNING_RATE)
        history = []  # total energy since the late terms switched on (the sum jumps there)
        it = 0
        for it in range(iterations):
            late = it >= iterations * LATE_TERMS_AFTER
            e = self.total(self.terms(q, T_object_palm, targets, active_zones, late))
            opt.zero_grad()
            e.sum().backward()
            opt.step()
            if late:
                history.append(float(e.detach().sum()))
            if len(history) > 10 and history[-11] - history[-1] < CONVERGENCE_RTOL * abs(history[-11]):
                break
        with torch.no_grad():
            q = self.hand.model.clamp(q)  # E_j keeps q near the limits; the output is inside them
            final = self.terms(q, T_object_palm, targets, active_zones, late=True)
        return q.detach(), {k: v.detach() for k, v in final.items()}, it + 1
