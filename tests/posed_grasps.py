"""Hand-posed grasps on primitive objects, for recogniser tests.

Joint values are chosen by hand (Shadow pinches by a small random search around a
pinch, then frozen here). The sphere is then placed so that it is tangent to the
intended zones: its centre minimises the spread of the distances to those zones'
nearest points, and its radius is their mean plus 2 mm of squeeze.
"""

from __future__ import annotations

import numpy as np
import torch
import trimesh

#: Radius added to the fitted sphere so the intended zones are touched (< the 5 mm contact gate).
SQUEEZE_M = 0.002

CASES = {
    "allegro": {
        "M3": ({"joint_1.0": 0.6, "joint_2.0": 0.5, "joint_3.0": 0.4, "joint_12.0": 1.3, "joint_13.0": 0.3, "joint_14.0": 0.5, "joint_15.0": 0.5}, [10, 11, 22]),
        "M4": ({"joint_1.0": 0.6, "joint_2.0": 0.5, "joint_3.0": 0.4, "joint_5.0": 0.6, "joint_6.0": 0.5, "joint_7.0": 0.4, "joint_12.0": 1.3, "joint_13.0": 0.3, "joint_14.0": 0.5, "joint_15.0": 0.5}, [10, 11, 14, 15, 22]),
        "M5": ({"joint_1.0": 0.6, "joint_2.0": 0.5, "joint_3.0": 0.4, "joint_5.0": 0.6, "joint_6.0": 0.5, "joint_7.0": 0.4, "joint_9.0": 0.6, "joint_10.0": 0.5, "joint_11.0": 0.4, "joint_12.0": 1.3, "joint_13.0": 0.3, "joint_14.0": 0.5, "joint_15.0": 0.5}, [10, 11, 14, 15, 17, 22]),
        "M21": ({"joint_1.0": 0.9, "joint_2.0": 0.9, "joint_3.0": 0.9, "joint_5.0": 0.9, "joint_6.0": 0.9, "joint_7.0": 0.9, "joint_9.0": 0.9, "joint_10.0": 0.9, "joint_11.0": 0.9, "joint_12.0": 1.3, "joint_13.0": 0.6, "joint_14.0": 0.6, "joint_15.0": 0.6}, [1, 3, 6, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 20, 21, 22]),
    },
    "shadow": {
        "M2": ({"FFJ3": 0.93, "FFJ2": 1.1, "FFJ1": 0.37, "THJ5": 0.4, "THJ4": 0.85, "THJ2": -0.23, "THJ1": 0.64}, [9, 11, 22]),
        "M3": ({"FFJ3": 0.88, "FFJ2": 0.5, "FFJ1": 0.87, "THJ5": 0.44, "THJ4": 1.2, "THJ2": 0.03, "THJ1": 0.13}, [10, 11, 22]),
        "M4": ({"FFJ3": 0.57, "FFJ2": 0.9, "FFJ1": 1.14, "MFJ3": 0.57, "MFJ2": 0.9, "MFJ1": 1.14, "THJ5": 0.39, "THJ4": 1.16, "THJ2": -0.25, "THJ1": 0.56}, [10, 11, 14, 15, 22]),  # THJ1 0.46 left the thumb middle 4.2 mm off the ball (gate 5 mm); 0.56: 9 mm
        "M12": ({"FFJ3": 0.9, "FFJ2": 0.5, "FFJ1": 0.3, "THJ5": 0.9, "THJ4": 1.2, "THJ2": 0.3, "THJ1": 0.3}, [8, 9, 10, 11, 20, 21, 22]),
        "M20": ({"FFJ3": 1.0, "FFJ2": 1.0, "FFJ1": 0.8, "MFJ3": 1.0, "MFJ2": 1.0, "MFJ1": 0.8, "RFJ3": 1.0, "RFJ2": 1.0, "RFJ1": 0.8, "LFJ3": 1.0, "LFJ2": 1.0, "LFJ1": 0.8}, [1, 3, 6, 8, 12, 16, 18, 10, 14, 17, 19]),
        "M21": ({"FFJ3": 1.0, "FFJ2": 1.0, "FFJ1": 0.8, "MFJ3": 1.0, "MFJ2": 1.0, "MFJ1": 0.8, "RFJ3": 1.0, "RFJ2": 1.0, "RFJ1": 0.8, "LFJ3": 1.0, "LFJ2": 1.0, "LFJ1": 0.8, "THJ5": 0.9, "THJ4": 1.2, "THJ2": 0.3, "THJ1": 0.5}, [1, 2, 3, 6, 8, 12, 16, 18, 10, 14, 17, 19, 20, 21, 22]),
    },
}


def pose(hand, joints: dict[str, float]) -> torch.Tensor:
    q = hand.model.pose("straight").clone()
    for name, value in joints.items():
        q[hand.spec.joints.index(name)] = value
    return q


def tangent_sphere(H: torch.Tensor, zone: torch.Tensor, zones: list[int], steps: int = 300) -> tuple[np.ndarray, float]:
    """Centre (3,) and radius of a sphere touching the given zones of handprint H (N, 3)."""
    groups = [H[zone == k] for k in zones]
    centroids = torch.stack([g.mean(0) for g in groups])
    targets = []
    for i, g in enumerate(groups):  # each zone's 10 points facing the other zones
        others = torch.cat([centroids[:i], centroids[i + 1:]]).mean(0)
        targets.append(g[torch.argsort((g - others).norm(dim=1))[:10]])
    c = centroids.mean(0).clone().requires_grad_(True)
    opt = torch.optim.Adam([c], lr=2e-3)
    for _ in range(steps):
        d = torch.stack([(t - c).norm(dim=1).min() for t in targets])
        loss = ((d - d.mean()) ** 2).sum() + 1e-3 * d.mean()
        opt.zero_grad()
        loss.backward()
        opt.step()
    d = torch.stack([(t - c).norm(dim=1).min() for t in targets]).detach()
    return c.detach().numpy().astype(float), float(d.mean()) + SQUEEZE_M


def posed_sphere(hand, joints, zones) -> tuple[torch.Tensor, trimesh.Trimesh]:
    """(q, sphere mesh in the palm frame) for one case."""
    q = pose(hand, joints)
    H = hand.handprint.at(hand.model, q[None])[0, :, :3].detach()
    centre, radius = tangent_sphere(H, hand.handprint.zone, zones)
    sphere = trimesh.creation.icosphere(subdivisions=4, radius=radius)
    sphere.apply_translation(centre)
    return q, sphere


def write_posed_grasp_file(folder, hand, case: str = "M4", copies: int = 3):
    """A grasp file (and its ball.stl) in `folder` with `copies` records of one posed case of
    `hand`: the grasp itself, then the same joints asked as other topologies (the files the
    viewer and picture tests open). Returns (path, q, T_palm_object, ball path)."""
    import json
    from pathlib import Path

    joints, zones = CASES[hand.name][case]
    q, sphere = posed_sphere(hand, joints, zones)
    centre = sphere.bounding_box.centroid.copy()
    sphere.apply_translation(-centre)
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    ball = folder / "ball.stl"
    sphere.export(ball)
    T = np.eye(4)
    T[:3, 3] = centre
    T_approach = T.copy()
    T_approach[:3, 3] += 0.05 * np.asarray(hand.spec.palm_direction, dtype=float)
    joint_values = hand.model.joint_dict(q.numpy())
    record = {"T_palm_objectfile": T.tolist(), "T_palm_objectfile_approach": T_approach.tolist(), "joints": joint_values,
              "pregrasp_joints": hand.model.joint_dict(hand.model.pose("open").numpy()), "max_penetration_mm": 1.0,
              "checks": {"label_check": True, "force_closure": True, "final_check": True}}
    topologies = [case] + [t for t in ("M3", "M12", "M21") if t != case]
    data = {"format": "cotograsp-grasps", "format_version": 2, "hand": hand.name, "object": {"path": "ball.stl", "scale": 1.0},
            "grasps": [dict(record, requested_topology=topologies[k % len(topologies)]) for k in range(copies)]}
    path = folder / "posed.json"
    path.write_text(json.dumps(data))
    return path, q.numpy(), T, ball
