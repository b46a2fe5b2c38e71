"""Full validation of an embodiment: schema, URDF cross-checks, handprint, palm direction.

`coto embodiment validate` and `coto embodiment add` run this; a plugin's contract
tests run it too (tests/contract.py).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch

from cotograsp_sdk.embodiment.loading import Embodiment
from cotograsp_sdk.embodiment.pybullet_meshes import check_loads
from cotograsp_sdk.zones import PALM_ZONE_IDS
from cotograsp_sdk.errors import SpecError
from cotograsp_sdk.hand import Hand
from cotograsp_sdk.kinematics.collision_geometry import mesh_files
from cotograsp_sdk.network.checkpoint import META_NAME, WORKSPACE_NAME

#: Mean move of the finger handprint points from the straight to the canonical pose
#: along the palm direction must exceed this: fingers curl towards the palm side.
MIN_CURL_TOWARDS_PALM_M = 0.003
#: A zone with fewer handprint points than this gets a warning: its labels, barycentre and
#: the label check rest on a handful of points (the shipped hands' smallest zone has 36).
MIN_ZONE_POINTS = 20
#: The declared pose_sampling.finger_direction must lie within about 45 deg of the measured one
#: (fingers spread and the thumb pull the mean off the middle finger's axis by 10-20 deg).
MIN_FINGER_DIRECTION_COS = 0.7


def validate(emb: Embodiment) -> tuple[Hand, dict]:
    """Raise SpecError on the first failing stage; return the hand and a summary."""
    hand = Hand(emb)  # schema already checked; this checks links/joints/poses against the URDF
    hp = hand.handprint  # every zone gets points
    finger = ~torch.isin(hp.zone, torch.tensor(sorted(PALM_ZONE_IDS)))
    straight = hp.at(hand.model, hand.model.pose("straight")[None])[0, finger, :3]
    curled = hp.at(hand.model, hand.model.pose("canonical")[None])[0, finger, :3]
    v = torch.tensor(emb.spec.palm_direction)
    curl = float(((curled - straight) @ v).mean())
    if curl <= MIN_CURL_TOWARDS_PALM_M:
        raise SpecError(str(emb.spec_path), [(emb.line_of("palm_direction"), "palm_direction",
            f"fingers move {curl * 1000:.1f} mm along {emb.spec.palm_direction} from the straight to the canonical pose "
            f"(need > {MIN_CURL_TOWARDS_PALM_M * 1000:.0f} mm): the palm direction must point out of the palm, "
            "the side the fingers curl towards (or the canonical pose is not curled)")])
    declared, measured = np.asarray(emb.spec.pose_sampling.finger_direction), hand.measured_finger_direction()
    if declared @ measured < MIN_FINGER_DIRECTION_COS:
        raise SpecError(str(emb.spec_path), [(emb.line_of("pose_sampling", "finger_direction") or emb.line_of("pose_sampling"),
            "pose_sampling.finger_direction",
            f"{list(declared)} disagrees with the hand: its fingers point along {np.round(measured, 2).tolist()} "
            f"from the palm at the straight pose (palm frame; need cos > {MIN_FINGER_DIRECTION_COS}); "
            "min_height_m is measured along this direction")])
    for name in ("open", "straight", "canonical"):
        hits = hand.collision.describe(hand.model.pose(name))
        if hits:
            raise SpecError(str(emb.spec_path), [(emb.line_of("poses", name), f"poses.{name}",
                f"the {name} pose self-collides between {hits}; fix the pose or add these to self_collision.ignore_pairs")])
    counts = {int(z): int((hp.zone == z).sum()) for z in hp.zone_ids()}
    physics = check_loads(emb)  # the physics check can load it (after the conversions `add` makes)
    return hand, {"name": emb.name, "dof": hand.model.dof, "zones": counts, "curl_towards_palm_m": curl,
                  "coupled_joints": {f: m.leader for f, m in hand.model.mimic.items()},
                  "meshes_to_convert": physics["converted"],
                  "joints_without_effort": [j for j in emb.spec.joints
                                            if not (getattr(hand.model.urdf.joint_map[j].limit, "effort", 0) or 0) > 0]}


def files_to_copy(emb: Embodiment) -> list[Path]:
    """URDF, meshes and checkpoint (weights, record, workspace): what `coto embodiment add`
    stores with the YAML. Every path is resolved (symlinks, `..`) before the inside test."""
    files = [emb.urdf_path, *mesh_files(emb.urdf_path)]
    if emb.checkpoint_path and emb.checkpoint_path.is_file():
        files.append(emb.checkpoint_path)
        for name in (META_NAME, WORKSPACE_NAME):  # the weights are unusable without their record
            sibling = emb.checkpoint_path.with_name(name)
            if sibling.is_file():
                files.append(sibling.resolve())
    outside = [f for f in files if not f.is_relative_to(emb.folder)]
    if outside:
        raise SpecError(str(emb.spec_path), [(emb.line_of("urdf"), "urdf",
            f"files the hand needs lie outside the YAML's folder {emb.folder}: {[str(f) for f in outside]}; "
            "keep the URDF and its meshes under the YAML's folder")])
    return files
