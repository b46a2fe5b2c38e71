"""Contact targets chosen for stability: per zone one of its predicted points, the choice that
best balances the wrenches of unit normal forces (the force-closure residual of DFC-style
grasp synthesis: the hand's closing presses every contacting finger with about the same force
along the surface normal, so contacts whose normals do not cancel push the object out).

    residual = |sum_i n_i|^2 + |sum_i (p_i - c) x n_i / r|^2

n_i inward unit normals, c the object's centre (the centred frame's origin), r its radius.
"""

from __future__ import annotations

import numpy as np

from cotograsp_sdk.synthesis.force_closure import MAX_PROJECTION_M

#: Predicted points kept per zone as candidates (a random subset; the network predicts tens).
CANDIDATES_PER_ZONE = 24
#: Random combinations scored per candidate set; the barycentre choice is always one of them.
COMBINATIONS = 512


def wrench_residual(points: np.ndarray, inward_normals: np.ndarray, radius_m: float) -> np.ndarray:
    """(..., K, 3) contact points (object centred frame, metres) and inward unit normals ->
    (...) the residual above (unitless)."""
    force = inward_normals.sum(-2)
    torque = np.cross(points, inward_normals).sum(-2) / radius_m
    return (force ** 2).sum(-1) + (torque ** 2).sum(-1)


def stable_targets(contacts: dict[int, np.ndarray], nearest, radius_m: float, rng: np.random.Generator
                   ) -> tuple[dict[int, np.ndarray], dict[int, np.ndarray]]:
    """zone -> chosen contact point on the object and its inward normal.

    Args:
        contacts: zone -> (n, 3) predicted points, object centred frame.
        nearest: callable (P, 3) -> (surface points, outward normals, distances), object frame.
        radius_m: the object's radius (half its largest extent).
        rng: draws the candidate subsets and combinations.
    A zone none of whose points lies within MAX_PROJECTION_M of the object has no target.
    """
    queried, queries = [], []  # per zone with points: its barycentre, then its kept points
    for z in sorted(contacts):
        pts = np.asarray(contacts[z], dtype=float)
        if len(pts) == 0:
            continue
        order = np.argsort(np.linalg.norm(pts - pts.mean(0), axis=1))  # first: nearest the barycentre
        keep = order[:1].tolist() + rng.permutation(order[1:])[:CANDIDATES_PER_ZONE - 1].tolist()
        queried.append(z)
        queries.append(np.concatenate([pts.mean(0, keepdims=True), pts[keep]]))
    if not queried:
        return {}, {}
    # One nearest-surface query for every zone's points (each point's answer is its own).
    split_at = np.cumsum([len(x) for x in queries])[:-1]
    per_zone = (np.split(np.asarray(a), split_at) for a in nearest(np.concatenate(queries)))
    zones, cand_p, cand_n = [], [], []
    for z, p, n, d in zip(queried, *per_zone):
        ok = d <= MAX_PROJECTION_M
        if not ok.any():
            continue
        zones.append(z)
        cand_p.append(p[ok])
        cand_n.append(-n[ok])
    if not zones:
        return {}, {}
    sizes = np.array([len(c) for c in cand_p])
    pick = (rng.random((COMBINATIONS, len(zones))) * sizes).astype(int)
    pick[0] = 0  # the barycentre's projection (or the nearest kept point when it was too far)
    P = np.stack([cand_p[k][pick[:, k]] for k in range(len(zones))], axis=1)  # (C, K, 3)
    N = np.stack([cand_n[k][pick[:, k]] for k in range(len(zones))], axis=1)
    best = int(np.argmin(wrench_residual(P, N, radius_m)))
    return {z: P[best, k] for k, z in enumerate(zones)}, {z: N[best, k] for k, z in enumerate(zones)}
