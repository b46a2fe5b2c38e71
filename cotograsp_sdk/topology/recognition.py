"""Which topology a grasp realises: contact extraction and the asymmetric Tversky recogniser
(method.md section 7, seed section F)."""

from __future__ import annotations

from dataclasses import dataclass, field

import torch
from torch import Tensor

from cotograsp_sdk.tolerances import CONTACT_DISTANCE_M
from cotograsp_sdk.topology.templates import HandTopologies

#: Tversky weight of zones in contact that the topology does not have (extra zones).
TVERSKY_EXTRA_WEIGHT = 2.0
#: Tversky weight of the topology's zones that are not in contact (missing zones).
TVERSKY_MISSING_WEIGHT = 0.5
#: Below this best score the grasp is "unknown".
MIN_RECOGNITION_SCORE = 0.5
#: Fewer zones in contact than this: no grasp at all ("none").
MIN_CONTACT_ZONES = 2
#: Scores closer than this count as a tie.
TIE_TOLERANCE = 1e-9


def touching(distance_m: Tensor, signed_distance_m: Tensor) -> Tensor:
    """The one contact rule: a handprint point touches the object when it lies within
    CONTACT_DISTANCE_M of the object's surface, or inside it.

    Args:
        distance_m: (N,) distance of each hand point to the nearest object surface point (metres).
        signed_distance_m: (N,) the object's signed distance at each point (negative inside).
    Returns:
        (N,) bool.
    """
    return (distance_m < CONTACT_DISTANCE_M) | (signed_distance_m < 0)


def observed_zones(zone: Tensor, touching: Tensor) -> set[int]:
    """Zones (of handprint zone ids `zone` (N,)) with at least one touching point."""
    return set(int(z) for z in torch.unique(zone[touching]))


def tversky(observed: set[int], template: set[int]) -> float:
    """|O n A| / (|O n A| + 2 |O \\ A| + 0.5 |A \\ O|); 0 when nothing overlaps."""
    common = len(observed & template)
    denom = common + TVERSKY_EXTRA_WEIGHT * len(observed - template) + TVERSKY_MISSING_WEIGHT * len(template - observed)
    return common / denom if denom > 0 else 0.0


@dataclass
class Recognition:
    label: str  # a topology id, "unknown" or "none"
    score: float
    tied: list[str] = field(default_factory=list)  # all ids sharing the best score (len > 1: a tie)
    scores: dict[str, float] = field(default_factory=dict)
    observed: list[int] = field(default_factory=list)

    def credit(self, topology_id: str) -> float:
        """Share of this grasp that counts as `topology_id` (ties are split evenly)."""
        return 1.0 / len(self.tied) if topology_id in self.tied else 0.0

    def to_dict(self) -> dict:
        return {"label": self.label, "score": round(self.score, 4), "tied": self.tied, "observed_zones": self.observed,
                "scores": {k: round(v, 4) for k, v in self.scores.items()}}


def recognise(observed: set[int], topologies: HandTopologies) -> Recognition:
    obs = sorted(observed)
    if len(observed) < MIN_CONTACT_ZONES:
        return Recognition("none", 0.0, [], {}, obs)
    scores = {t.id: tversky(observed, set(t.zones)) for t in topologies.valid}
    best = max(scores.values())
    tied = [k for k, v in scores.items() if best - v <= TIE_TOLERANCE]
    if best < MIN_RECOGNITION_SCORE:
        return Recognition("unknown", best, [], scores, obs)
    return Recognition(tied[0], best, tied, scores, obs)
