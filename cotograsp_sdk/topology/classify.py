"""Recognise the topology of posed grasps: handprint at q, object in the palm frame, contacts."""

from __future__ import annotations

import numpy as np
import torch

from cotograsp_sdk.errors import CotoError
from cotograsp_sdk.hand import Hand
from cotograsp_sdk.objects.loading import GraspObject
from cotograsp_sdk.topology.recognition import Recognition, contact_mask, observed_zones, recognise
from cotograsp_sdk.topology.templates import HandTopologies

#: Object surface samples for contact tests (~1 mm spacing on a 10 cm object).
CONTACT_SURFACE_SAMPLES = 30_000


def hand_topologies(hand: Hand) -> HandTopologies:
    return HandTopologies(hand.spec.zone_ids(), hand_name=hand.name)


def classify_grasp(hand: Hand, obj: GraspObject, T_palm_object: np.ndarray, joints: dict[str, float],
                   mode: str = "euclidean", samples: tuple[np.ndarray, np.ndarray] | None = None) -> Recognition:
    """Recognition of one grasp. `T_palm_object` maps the object's (scaled) file frame to the palm frame."""
    missing = [j for j in hand.spec.joints if j not in joints]
    if missing:
        raise CotoError(f"grasp gives no value for joints {missing} of hand {hand.name!r}")
    q = torch.tensor([[joints[j] for j in hand.spec.joints]], dtype=torch.float32)
    with torch.no_grad():
        H = hand.handprint.at(hand.model, q)[0]
    pts, nrm = samples if samples is not None else obj.surface_samples(CONTACT_SURFACE_SAMPLES)
    T = np.asarray(T_palm_object) @ obj.T_original_centred
    p = torch.tensor(pts @ T[:3, :3].T + T[:3, 3], dtype=torch.float32)
    n = torch.tensor(nrm @ T[:3, :3].T, dtype=torch.float32)
    touching = contact_mask(H[:, :3], p, n, mode)
    return recognise(observed_zones(hand.handprint.zone, touching), hand_topologies(hand))
