"""Force-closure check of predicted contacts (seed section D).

Per predicted zone: the barycentre of its workspace points, projected onto the object
(nearest surface point; dropped when farther than MAX_PROJECTION_M). Coulomb friction
cones with FRICTION_EDGES edges; force closure iff the origin lies strictly inside the
convex hull of the unit contact wrenches.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import nnls
from scipy.spatial import ConvexHull, QhullError

from cotograsp_sdk.tolerances import DISTINCT_CONTACT_M

#: Coulomb friction coefficient of the check (paper: 0.3).
FRICTION_MU = 0.3
#: Edges of the linearised friction cone (paper: 8). Even: contacts_in_force_closure tests
#: every other edge first.
FRICTION_EDGES = 8
if FRICTION_EDGES % 2:
    raise ValueError("FRICTION_EDGES must be even")
#: A zone barycentre farther than this from the object is not a contact (paper code: 3 cm).
MAX_PROJECTION_M = 0.03
#: "Strictly inside": every hull facet must pass the origin by at least this margin
#: (wrench units: newtons, torques divided by the object's radius).
INTERIOR_MARGIN = 1e-6
#: Weight of the "weights sum to 1" row in origin_separated's non-negative least squares (unitless,
#: against wrench entries of about 1): large enough that the weights it finds put the point near
#: the hull's point nearest the origin, small enough to keep the system well conditioned. Any
#: weights give a point of the hull once normalised, and the direction found is checked against
#: every wrench, so this tunes how often a separation is found, never a verdict.
SIMPLEX_ROW_WEIGHT = 10.0
#: Contacts of the spread-out subset that contacts_in_force_closure tests first in a larger set
#: (a power grasp's 15-22 contacts: 14-28 ms per verdict). On the dev sets in force closure with
#: more than 6 contacts, 6 spread ones were in closure themselves for 164 of 194, in about 2 ms.
CLOSURE_SUBSET_CONTACTS = 6


def contact_wrenches(points: np.ndarray, inward_normals: np.ndarray, centre: np.ndarray, radius_m: float,
                     mu: float = FRICTION_MU, edges: int = FRICTION_EDGES) -> np.ndarray:
    """(K * edges, 6) unit-force wrenches [f, (p - c) x f / radius] of K contacts (points (K, 3)
    metres, inward unit normals (K, 3)); rows contact by contact, each contact's edges in turn."""
    n = np.asarray(inward_normals, dtype=float).reshape(-1, 3)
    # Tangents: the normal crossed with x, or with y where the normal is near x.
    axis = np.where((np.abs(n[:, 0]) < 0.9)[:, None], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
    t1 = np.cross(n, axis)
    t1 /= np.linalg.norm(t1, axis=-1, keepdims=True)
    t2 = np.cross(n, t1)
    # Scalar cos and sin: numpy's vectorised ones differ from them in the last bit, and a verdict
    # at the hull's margin would follow.
    cos, sin = np.array([(np.cos(a), np.sin(a)) for a in np.linspace(0, 2 * np.pi, edges, endpoint=False)]).T
    f = n[:, None] + mu * (cos[None, :, None] * t1[:, None] + sin[None, :, None] * t2[:, None])  # (K, edges, 3)
    f /= np.linalg.norm(f, axis=-1, keepdims=True)
    torque = np.cross((np.asarray(points, dtype=float).reshape(-1, 3) - centre)[:, None], f) / radius_m
    return np.concatenate([f, torque], -1).reshape(-1, 6)


def distinct_contacts(points: np.ndarray) -> int:
    kept: list[np.ndarray] = []
    for p in points:
        if all(np.linalg.norm(p - k) >= DISTINCT_CONTACT_M for k in kept):
            kept.append(p)
    return len(kept)


def ferrari_canny(wrenches: np.ndarray) -> float:
    """Radius of the largest ball about the origin inside the hull of the unit wrenches (> 0 iff
    force closure, in the wrenches' units); -1.0 when they do not span 6-D or miss the origin."""
    if len(wrenches) < 7:
        return -1.0
    try:
        hull = ConvexHull(wrenches)
    except (QhullError, ValueError):  # degenerate: the wrenches do not span 6-D
        return -1.0
    radius = float(-hull.equations[:, -1].max())
    return radius if radius > INTERIOR_MARGIN else -1.0


def closure_quality(wrenches: np.ndarray) -> float:
    """ferrari_canny's value, without the hull where origin_separated proves it -1.0 (most
    contact sets that are not in closure: the record's `contact_closure` of every optimised
    candidate is this)."""
    return -1.0 if origin_separated(wrenches) else ferrari_canny(wrenches)


def is_force_closure(wrenches: np.ndarray) -> bool:
    return ferrari_canny(wrenches) > 0


def origin_separated(wrenches: np.ndarray) -> bool:
    """True when a unit direction d is found with w . d <= INTERIOR_MARGIN / 2 for every wrench w
    (m, 6): the hull then lies in that half-space, so its largest ball about the origin is no
    wider than INTERIOR_MARGIN / 2 and ferrari_canny says -1. False proves nothing (Qhull decides).
    Tried: the least singular direction (both signs; wrenches in one hyperplane through the
    origin, as of two contacts), then the direction towards the origin from the hull's point
    nearest it, found as non-negative least squares (Lawson-Hanson, scipy's nnls, about 0.1 ms):
    min |W^T l|^2 + (SIMPLEX_ROW_WEIGHT (sum l - 1))^2 over l >= 0. On the dev contact sets that
    reached Qhull after 24 Gilbert steps (which this replaced), 439 of 453 not in closure were
    found separated; a 6-D hull costs 1-2 ms."""
    W = np.asarray(wrenches, dtype=float)
    limit = INTERIOR_MARGIN / 2
    if len(W) < 7:
        return True  # ferrari_canny: fewer than 7 points span no 6-D hull
    d = np.linalg.svd(W, full_matrices=False)[2][-1]
    s = W @ d
    if s.max() <= limit or -s.min() <= limit:
        return True
    A = np.vstack([W.T, np.full((1, len(W)), SIMPLEX_ROW_WEIGHT)])  # (7, m)
    b = np.zeros(7)
    b[-1] = SIMPLEX_ROW_WEIGHT
    try:
        weights, _ = nnls(A, b)
    except RuntimeError:  # no convergence within scipy's iterations: nothing proved
        return False
    total = weights.sum()
    if total <= 0:
        return False
    x = W.T @ weights / total  # a point of the hull, near its point nearest the origin
    norm = np.linalg.norm(x)
    return bool(norm > limit and (W @ x).min() / norm >= -limit)  # every w . (-x / |x|) <= limit


def contacts_in_force_closure(points: np.ndarray, inward_normals: np.ndarray, radius_m: float) -> bool:
    """Whether K contacts (object centred frame, metres; inward unit normals) are in force
    closure with FRICTION_MU cones of FRICTION_EDGES edges. Subsets are tested first: the hull
    of a subset of the wrenches lies inside the full set's hull, so if it holds a ball about the
    origin so does the full one. First, in a set of more than CLOSURE_SUBSET_CONTACTS contacts,
    that many spread-out ones with every other cone edge; then every contact with every other
    edge; only when neither holds the ball is the full set's hull built. The verdict is the full
    test's, except where Qhull fails on the full set and not on a subset (once in the dev run:
    Allegro random_014 M8, halved radius 0.037, full hull refused), which is now the pass it is.
    A power grasp's 15-18 contacts took 50 ms per 6-D hull, its halved cones 9 ms."""
    wrenches = contact_wrenches(points, inward_normals, np.zeros(3), radius_m)
    if origin_separated(wrenches):  # then every subset is too: every verdict False
        return False
    per_contact = wrenches.reshape(len(points), FRICTION_EDGES, 6)
    if len(points) > CLOSURE_SUBSET_CONTACTS:
        spread = per_contact[spread_out(np.asarray(points, dtype=float), CLOSURE_SUBSET_CONTACTS), ::2]
        if is_force_closure(spread.reshape(-1, 6)):
            return True
    return is_force_closure(per_contact[:, ::2].reshape(-1, 6)) or is_force_closure(wrenches)


def spread_out(points: np.ndarray, k: int) -> np.ndarray:
    """(k,) indices of k of the points (P, 3), each the farthest from those chosen before it
    (farthest-point order from the first): a subset that spans the set."""
    chosen = [0]
    gap = np.linalg.norm(points - points[0], axis=1)
    while len(chosen) < min(k, len(points)):
        i = int(gap.argmax())
        chosen.append(i)
        gap = np.minimum(gap, np.linalg.norm(points - points[i], axis=1))
    return np.array(chosen)


def project_zone_barycentres(contacts: dict[int, np.ndarray], nearest) -> tuple[dict[int, np.ndarray], dict[int, np.ndarray]]:
    """zone -> barycentre projected on the object, and its inward normal.

    Args:
        contacts: zone -> (n, 3) predicted points, object frame.
        nearest: callable (P, 3) -> (surface points, outward normals, distances), object frame.
    """
    zones = sorted(contacts)
    bary = np.stack([contacts[z].mean(0) for z in zones]) if zones else np.zeros((0, 3))
    if not zones:
        return {}, {}
    p, n, d = nearest(bary)
    keep = d <= MAX_PROJECTION_M
    return ({z: p[i] for i, z in enumerate(zones) if keep[i]}, {z: -n[i] for i, z in enumerate(zones) if keep[i]})
