"""Diversity of found grasps: std of the palm translation (m), rotation (rad) and joints (rad)."""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from cotograsp_sdk.record import GraspRecord


def diversity(grasps: list[GraspRecord]) -> dict[str, float | None]:
    """Mean over axes of the per-axis std, over grasps of one hand (at least 2)."""
    if len(grasps) < 2:
        return {"t_std_m": None, "R_std_rad": None, "Q_std_rad": None}
    T = np.array([g.T_palm_objectfile for g in grasps])
    rotvec = Rotation.from_matrix(T[:, :3, :3]).as_rotvec()
    names = sorted(grasps[0].joints)
    Q = np.array([[g.joints[n] for n in names] for g in grasps])
    return {"t_std_m": float(T[:, :3, 3].std(0).mean()), "R_std_rad": float(rotvec.std(0).mean()),
            "Q_std_rad": float(Q.std(0).mean())}
