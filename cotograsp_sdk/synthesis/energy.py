"""Energy optimisation of the joints and a small object-pose refinement (seed section D,
Eq. 15-19), batched over grasps.

The joints move the hand in its palm frame, and the refinement moves the object there:
T_palm_object' = [R(delta_r) R, t + delta_t], a rotation about the object's centre. Every term
but E_spen is read in the object's centred frame, where its SDF and the contact targets live:
the link transforms are composed with the inverse of T_palm_object' before the hand's points are
moved, so the points land there directly.

Contact targets are one point per zone, the same points the force-closure check uses: by
default the predicted point that best balances the contact wrenches (synthesis/stable_targets.py),
else the barycentre of the zone's predicted contacts projected onto the object. Measured on dev
objects: pulling each zone to every one of its (tens of) predicted points left the zone
between them, 2-3 cm from the object, and curled neighbouring phalanges onto it.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch
from torch import Tensor

from cotograsp_sdk.hand import Hand
from cotograsp_sdk.objects.geometry import ObjectGeometry
from cotograsp_sdk.synthesis.adam import Adam
from cotograsp_sdk.tolerances import REPULSION_MARGIN_M
from cotograsp_sdk.zones import NUM_CLASSES, PART_ZONE_IDS, ZONES

#: (NUM_CLASSES,) zone id -> its hand part's index in PART_ZONE_IDS' order (class 0: index 0, never a target).
PART_OF_ZONE = torch.tensor([0] + [list(PART_ZONE_IDS).index(ZONES[z][1]) for z in range(1, NUM_CLASSES)])

#: Adam steps: joints (authors' code: 0.05 rad), pose translation (m) and rotation (rad).
OPT_LEARNING_RATE = 0.05
POSE_LEARNING_RATE_M = 0.002
POSE_LEARNING_RATE_RAD = 0.01
#: The refinement stays small: the pose sampler chose the approach (metres, radians).
POSE_REFINE_MAX_M = 0.02
POSE_REFINE_MAX_RAD = 0.2
#: Iterations (authors' code: 75); E_spen and E_rep switch on after this fraction.
OPT_ITERATIONS = 75
LATE_TERMS_AFTER = 1 / 3
#: Stop early when the total energy improved less than this (relative) over 10 iterations.
CONVERGENCE_RTOL = 1e-3
#: E_pen / E_rep use every k-th handprint point (2048 -> 512: ~8 mm spacing, every zone keeps
#: points; 4x faster per iteration). E_dist uses the full handprint (few targets, cheap).
HANDPRINT_STRIDE = 4
#: E_touch asks each requested zone to come this close (metres): inside the recogniser's 5 mm
#: contact gate with room to spare, short of pressing into the object (E_pen's business).
TOUCH_GAP_M = 0.002


@dataclass
class ContactTargets:
    """One target per zone, padded: points (B, K, 3) in the object's centred frame, zone (B, K), mask (B, K)."""

    points: Tensor
    zone: Tensor
    mask: Tensor

    @staticmethod
    def from_lists(items: list[dict[int, Tensor]]) -> "ContactTargets":
        """items: per grasp, zone -> (3,) target point (object frame). On the CPU (`to` moves them)."""
        K = max(1, max(len(d) for d in items))
        B = len(items)
        pts, zone, mask = torch.zeros(B, K, 3), torch.zeros(B, K, dtype=torch.long), torch.zeros(B, K, dtype=torch.bool)
        for b, d in enumerate(items):
            for k, (z, v) in enumerate(sorted(d.items())):
                pts[b, k], zone[b, k], mask[b, k] = torch.as_tensor(v, dtype=torch.float32), z, True
        return ContactTargets(pts, zone, mask)

    def to(self, device: torch.device) -> "ContactTargets":
        return ContactTargets(self.points.to(device), self.zone.to(device), self.mask.to(device))

    def select(self, rows: Tensor) -> "ContactTargets":
        """The targets of grasps `rows` (R,) long, in that order (a grasp may appear twice)."""
        return ContactTargets(self.points[rows], self.zone[rows], self.mask[rows])


@dataclass
class ZoneSearch:
    """Every (target, point of the target's zone) pair of a padded target set, flat: S entries
    instead of the (B, K, P) table padded to the largest zone (Shadow's power grasps: 22 targets
    x 306 points per row where their zones hold 1,837; the search was 40 % of a 192-row step).
    Entries run row by row, target by target, each zone's points in ascending index order."""

    segment: Tensor  # (S,) long: b * K + k, the target each entry belongs to
    point: Tensor  # (S,) long: the handprint point (index into N)
    flat_point: Tensor  # (S,) long: b * N + point, into H viewed (B * N, 3)
    target: Tensor  # (S, 3) the entry's target point
    entry: Tensor  # (S,) long: 0 .. S - 1

    @staticmethod
    def of(targets: ContactTargets, zone_index: Tensor, zone_valid: Tensor, num_points: int) -> "ZoneSearch":
        """zone_index, zone_valid: Handprint.zone_points, (NUM_CLASSES, P) each."""
        b, k, j = zone_valid[targets.zone].nonzero(as_tuple=True)  # row-major: b, then k, then j ascending
        point = zone_index[targets.zone[b, k], j]
        return ZoneSearch(b * targets.zone.shape[1] + k, point, b * num_points + point, targets.points[b, k],
                          torch.arange(len(b), device=b.device))


#: (1, 1, 4) the last row of a homogeneous transform.
_HOMOGENEOUS_ROW = torch.tensor([[[0.0, 0.0, 0.0, 1.0]]])


def refined_pose(T_palm_object: Tensor, delta_t: Tensor, delta_r: Tensor) -> Tensor:
    """T_palm_object (B, 4, 4) moved by delta_t (B, 3) metres and rotated by the axis-angle
    delta_r (B, 3) radians about the object's centre, both in the palm frame."""
    # Built by stacking, not by writing into zeros: the same entries, a third of the ops.
    x, y, z = delta_r.unbind(-1)
    o = torch.zeros_like(x)
    K = torch.stack([o, -z, y, z, o, -x, -y, x, o], -1).view(-1, 3, 3)  # (B, 3, 3) skew(delta_r)
    R = torch.linalg.matrix_exp(K)
    top = torch.cat([R @ T_palm_object[:, :3, :3], (T_palm_object[:, :3, 3] + delta_t)[..., None]], -1)  # (B, 3, 4)
    return torch.cat([top, _homogeneous_rows(top)], 1)


class GraspEnergy:
    def __init__(self, hand: Hand, geometry: ObjectGeometry, wrench: bool = False, whole_surface: bool = False,
                 touch: bool = False, sliced_spen: bool = False):
        """The paper's energy unless switched (the pipeline switches per SynthesisOptions, whose
        defaults turn touch and whole_surface on).
        wrench: add E_wrench with the hand's energy_weights.wrench (else its weight is 0).
        touch: add E_touch with the hand's energy_weights.touch (else its weight is 0).
        whole_surface: E_pen over every link's whole surface (else over the handprint's points).
        sliced_spen: E_spen between the links' slice centres (else their centroids)."""
        self.hand, self.geo = hand, geometry
        self.handprint = hand.handprint
        self.every = torch.arange(0, len(hand.handprint.zone), HANDPRINT_STRIDE, device=hand.model.device)
        w = hand.spec.energy_weights
        self.w = {"dist": w.dist, "pen": w.pen, "spen": w.spen, "joint": w.joint, "rep": w.rep, "wrench": w.wrench if wrench else 0.0,
                  "touch": w.touch if touch else 0.0}
        self.radius_m = float(geometry.obj.extents.max()) / 2
        self.tau = hand.spec.self_collision.spen_margin_m
        self.collision = hand.collision
        self.whole_surface = whole_surface
        self.sliced_spen = sliced_spen
        self._search: tuple[ContactTargets, ZoneSearch] | None = None  # the last targets' (_zone_search)

    def terms(self, q: Tensor, T_palm_object: Tensor, targets: ContactTargets, active_zones: Tensor,
              late: bool) -> dict[str, Tensor]:
        """q (B, D) rad; T_palm_object (B, 4, 4) object centred frame -> palm; active_zones (B, NUM_CLASSES) bool.
        Returns (B,) per term."""
        hand = self.hand
        T = hand.model.link_transforms(q)  # (B, L, 4, 4) link -> palm
        # Every term but E_spen is read in the object's centred frame: the object transform is
        # folded into the link transforms (B x L 4x4 products), so the one matmul that moves
        # the points puts them there, instead of a (B, N, 3) x (3, 3) product per point set
        # (13 % of an iteration at 192 rows). Distances do not depend on the frame.
        T_object_link = _rigid_inverse(T_palm_object)[:, None] @ T  # (B, L, 4, 4) link -> object centred
        H = self.handprint.from_transforms(T_object_link, normals=False)  # (B, N, 3) object frame
        zone = self.handprint.zone
        # E_dist: each zone target to the nearest handprint point of its own zone, squared (m^2).
        # That point is found without gradients, then moved with them: the minimum's gradient
        # is that point's alone, and the (B, K, N) distances' backward was a tenth of an iteration.
        nearest, reachable = self._own_zone_nearest(targets, H.detach())  # (B, K) indices into H
        X = torch.gather(H, 1, nearest[..., None].expand(-1, -1, 3))  # (B, K, 3)
        e_dist = (((X - targets.points) ** 2).sum(-1) * (targets.mask & reachable)).sum(-1)
        # Object SDF at the sub-sampled hand points (object frame), metres.
        Ho, zs = H[:, self.every], zone[self.every]
        sdf = self.geo.signed_distance(Ho)  # (B, N/stride)
        # E_pen: depth inside the mesh or inside the convex parts PyBullet collides with (which
        # fill cavities), summed over the sub-sampled handprint, or with whole_surface over every
        # link's whole surface. The handprint holds only the surface that faces the grasp; the
        # backs and sides it lacks were what PyBullet found 5-20 mm deep in most grasps the
        # final check refused for penetration. Covering them alone held fewer grasps; with
        # E_touch pulling more of the hand onto the object, more held (results.md).
        if self.whole_surface:
            Xo = hand.surface.coordinates_from_transforms(T_object_link)  # (3, B, M) object frame
            e_pen = self.geo.penetration_depth_of_coordinates(Xo).sum(-1)
        else:
            e_pen = self.geo.penetration_depth(Ho).sum(-1)
        # E_touch: each requested zone's nearest (sub-sampled) point onto the object, squared
        # (m^2). E_dist pulls a zone to one predicted point; a zone that cannot reach it stops
        # short, and the recogniser, which asks only that the zone touch, reads it as missing.
        zone_gap = torch.full((len(sdf), NUM_CLASSES), float("inf"), dtype=sdf.dtype, device=sdf.device).scatter_reduce(
            1, zs.expand(len(sdf), -1), sdf, reduce="amin")  # (B, NUM_CLASSES) metres, inf: no points
        wanted = active_zones & torch.isfinite(zone_gap)
        e_touch = (torch.relu(torch.where(wanted, zone_gap, torch.zeros_like(zone_gap)) - TOUCH_GAP_M) ** 2).sum(-1)
        limits = torch.relu(q - hand.model.upper).pow(2).sum(-1) + torch.relu(hand.model.lower - q).pow(2).sum(-1)
        out = {"dist": e_dist, "pen": e_pen, "joint": limits, "touch": e_touch}
        if late:
            if self.sliced_spen:
                # One centroid per link misses two long links that overlap at their ends (Shadow:
                # proximal and middle phalanges of neighbouring fingers flexed apart, centroids
                # 20-34 mm apart while PyBullet saw the links 3-11 mm into each other).
                out["spen"] = self.collision.sliced_penetration(T)
            else:  # linear hinge between link centroids (authors' code; the paper squares it)
                out["spen"] = torch.relu(self.tau - self.collision.centroid_gaps(T)).sum(-1)
            inactive = ~active_zones[:, zs]  # (B, N/stride)
            out["rep"] = (torch.relu(REPULSION_MARGIN_M - sdf) * inactive).sum(-1)
            out["wrench"] = self._wrench(X, targets.zone, targets.mask) \
                if self.w["wrench"] > 0 else torch.zeros_like(e_dist)
        else:
            zero = torch.zeros_like(e_dist)
            out["spen"], out["rep"], out["wrench"] = zero, zero, zero
        return out

    def _own_zone_nearest(self, targets: ContactTargets, H: Tensor) -> tuple[Tensor, Tensor]:
        """(B, K) per target the index of its own zone's handprint point nearest it (H (B, N, 3),
        the same frame as the targets), and (B, K) whether its zone has handprint points (else
        the index is arbitrary: a padded target's zone 0 has none). The nearest of equals is the
        lowest index."""
        search = self._zone_search(targets, H.shape[1])
        own = H.reshape(-1, 3).index_select(0, search.flat_point)  # (S, 3)
        d2 = ((own - search.target) ** 2).sum(-1)  # (S,) m^2
        segments = targets.zone.numel()
        closest = torch.full((segments,), float("inf"), dtype=d2.dtype, device=d2.device).scatter_reduce(
            0, search.segment, d2, "amin")
        entry = torch.where(d2 == closest[search.segment], search.entry, len(d2))
        first = torch.full((segments,), len(d2), dtype=torch.long, device=d2.device).scatter_reduce(
            0, search.segment, entry, "amin")
        nearest = search.point[first.clamp_(max=max(0, len(d2) - 1))] if len(d2) else torch.zeros_like(first)
        return nearest.view_as(targets.zone), torch.isfinite(closest).view_as(targets.zone)

    def _zone_search(self, targets: ContactTargets, num_points: int) -> "ZoneSearch":
        """The search of _own_zone_nearest for these targets, built once per target set (the
        optimiser asks every step with the same one)."""
        if self._search is None or self._search[0] is not targets:
            self._search = (targets, ZoneSearch.of(targets, *self.handprint.zone_points, num_points))
        return self._search[1]

    def _wrench(self, Xo: Tensor, zone: Tensor, mask: Tensor) -> Tensor:
        """E_wrench (unitless: synthesis/stable_targets.py's residual, weighted by part_weights) of the
        hand's own contacts: per target zone (zone, mask (B, K)) its handprint point nearest the
        target (Xo (B, K, 3), object centred frame), with the object's inward SDF normal there.
        Normal forces that cancel, one per finger, are what the force-limited closing needs not
        to push the object away."""
        with torch.enable_grad():
            probe = Xo if Xo.requires_grad else Xo.detach().requires_grad_(True)
            (g,) = torch.autograd.grad(self.geo.signed_distance(probe).sum(), probe, create_graph=Xo.requires_grad)
        inward = -torch.nn.functional.normalize(g, dim=-1) * part_weights(zone, mask)[..., None]
        force = inward.sum(1)
        torque = torch.cross(Xo, inward, dim=-1).sum(1) / self.radius_m
        return (force ** 2).sum(-1) + (torque ** 2).sum(-1)

    def total(self, terms: dict[str, Tensor]) -> Tensor:
        return sum(self.w[k] * v for k, v in terms.items())

    def optimise(self, q0: Tensor, T_palm_object: Tensor, targets: ContactTargets, active_zones: Tensor,
                 iterations: int = OPT_ITERATIONS, refine_pose: bool = True) -> tuple[Tensor, Tensor, dict[str, Tensor], int]:
        """Adam on q from q0 (B, D) and, if refine_pose, on a bounded pose change.
        Returns q (B, D), the refined T_palm_object (B, 4, 4), final terms (B,), iterations run."""
        q = q0.clone().requires_grad_(True)
        delta_t = torch.zeros(len(q0), 3, device=q0.device, requires_grad=refine_pose)
        delta_r = torch.zeros(len(q0), 3, device=q0.device, requires_grad=refine_pose)
        params, lrs = [q], [OPT_LEARNING_RATE]
        if refine_pose:
            params, lrs = [q, delta_t, delta_r], [OPT_LEARNING_RATE, POSE_LEARNING_RATE_M, POSE_LEARNING_RATE_RAD]
        opt = Adam(params, lrs)
        history = []  # total energy since the late terms switched on (the sum jumps there)
        it = 0
        for it in range(iterations):
            late = it >= iterations * LATE_TERMS_AFTER
            e = self.total(self.terms(q, refined_pose(T_palm_object, delta_t, delta_r), targets, active_zones, late))
            opt.step(torch.autograd.grad(e.sum(), params))
            if refine_pose:
                with torch.no_grad():
                    delta_t.copy_(_clamp_norm(delta_t, POSE_REFINE_MAX_M))
                    delta_r.copy_(_clamp_norm(delta_r, POSE_REFINE_MAX_RAD))
            if late:
                history.append(float(e.detach().sum()))
            if len(history) > 10 and history[-11] - history[-1] < CONVERGENCE_RTOL * abs(history[-11]):
                break
        with torch.no_grad():
            q = self.hand.model.clamp(q)  # E_j keeps q near the limits; the output is inside them
            T = refined_pose(T_palm_object, delta_t, delta_r)
            final = self.terms(q, T, targets, active_zones, late=True)
        return q.detach(), T.detach(), {k: v.detach() for k, v in final.items()}, it + 1


def part_weights(zone: Tensor, mask: Tensor) -> Tensor:
    """(B, K) per target 1 / the number of the row's targets on its hand part (0 where masked
    out), for a padded batch of target zones (B, K) and mask (B, K): each part weighs one push."""
    part = PART_OF_ZONE.to(zone.device)[zone]
    per_part = torch.nn.functional.one_hot(part, len(PART_ZONE_IDS)) * mask[..., None]  # (B, K, parts)
    count = per_part.sum(1).gather(1, part)  # (B, K)
    return mask / count.clamp_min(1)


def _rigid_inverse(T: Tensor) -> Tensor:
    """(B, 4, 4) rigid transforms -> their inverses [R^T, -R^T t] (differentiable)."""
    R_inv = T[:, :3, :3].transpose(1, 2)
    top = torch.cat([R_inv, -(R_inv @ T[:, :3, 3:])], -1)  # (B, 3, 4)
    return torch.cat([top, _homogeneous_rows(top)], 1)


def _homogeneous_rows(top: Tensor) -> Tensor:
    """(B, 1, 4) the last rows of B homogeneous transforms whose top rows are `top` (B, 3, 4),
    on its device and in its dtype."""
    return _HOMOGENEOUS_ROW.to(top.device, top.dtype).expand(len(top), 1, 4)  # .to: itself on the CPU


def _clamp_norm(x: Tensor, limit: float) -> Tensor:
    n = x.norm(dim=-1, keepdim=True).clamp_min(1e-12)
    return x * (limit / n).clamp(max=1.0)
