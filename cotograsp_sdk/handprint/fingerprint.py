"""A hand's identity as the contact network sees it, with no names in it.

The network reads handprint surfaces and the workspace, both functions of the hand's
geometry and joint limits only; link, joint and hand names never reach it. So two hands
whose zones sit in the same places at the same poses, with the same joint limits, can share
a checkpoint and its workspace (a renamed copy of a shipped hand, a vendor URDF whose links
are named differently). The fingerprint is compared with tolerances, not hashed: float
rounding differs between machines, and a hash of rounded floats flips on a boundary.
"""

from __future__ import annotations

import numpy as np

#: Zone centres of two hands that share a network may differ by this much (metres): well
#: under the workspace spacing (~5 mm at 1,024 points) and the label gate (15 mm).
SAME_ZONE_CENTRE_M = 5e-4
#: Joint limits may differ by this much (radians; or metres for prismatic joints): URDFs
#: written with 3 vs 6 decimals agree.
SAME_LIMIT = 1e-3
#: Zone point counts may differ by this fraction (handprint sampling of near-identical
#: meshes moves a few points between neighbouring zones).
SAME_ZONE_COUNT_FRACTION = 0.1
#: Poses the zone centres are taken at: the pose with the fingers extended and a curled one,
#: so the kinematics are compared too.
FINGERPRINT_POSES = ("straight", "canonical")


def fingerprint(hand) -> dict:
    """{"limits": [[lo, hi] per spec joint], "zones": {id: count}, "<pose>": {id: [x, y, z]}},
    palm frame, metres; plain JSON (stored in a checkpoint's record)."""
    hp = hand.handprint
    out: dict = {"limits": [list(pair) for pair in zip(hand.model.lower.tolist(), hand.model.upper.tolist())],
                 "zones": {str(z): int((hp.zone == z).sum()) for z in hp.zone_ids()}}
    for pose in FINGERPRINT_POSES:
        pts = hand.handprint_at(hand.model.pose(pose))[0]
        out[pose] = {str(z): pts[hp.zone == z].mean(0).tolist() for z in hp.zone_ids()}
    return out


def same_surface(a: dict | None, b: dict | None) -> bool:
    """True when fingerprints a and b describe the same hand for the network (tolerances above)."""
    if not a or not b or set(a.get("zones", {})) != set(b.get("zones", {})):
        return False
    la, lb = np.asarray(a["limits"], dtype=float), np.asarray(b["limits"], dtype=float)
    if la.shape != lb.shape or np.abs(la - lb).max(initial=0.0) > SAME_LIMIT:
        return False
    for z, n in a["zones"].items():
        if abs(n - b["zones"][z]) > SAME_ZONE_COUNT_FRACTION * max(n, b["zones"][z]):
            return False
    for pose in FINGERPRINT_POSES:
        if pose not in a or pose not in b:
            return False
        ca = np.asarray([a[pose][z] for z in a["zones"]], dtype=float)
        cb = np.asarray([b[pose][z] for z in a["zones"]], dtype=float)
        if np.linalg.norm(ca - cb, axis=-1).max() > SAME_ZONE_CENTRE_M:
            return False
    return True
