"""The embodiment schema: everything a hand plugin declares (method.md section 1).

Strict pydantic v2 models with extra keys forbidden; `schema_version` lets later
versions migrate old files. Units are in the field names (`_m`, `_rad`).

Convention: a half-space filter keeps the points p, expressed in `frame` at the
straight pose, with `normal . p >= offset_m`. Zone entries are tried in file
order and a point gets the first entry whose links and filters match, so a
catch-all entry (e.g. "palm points not in 2..7") goes after the specific ones.
One zone id may have several entries (a zone spanning parts of several links);
the zone is their union.
"""

from __future__ import annotations

import math
from typing import Annotated, Literal

from annotated_types import Len
from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

SCHEMA_VERSION = 1

from cotograsp_sdk.zones import NUM_ZONES

#: How far from 1 the norm of a "unit" vector may be before it is refused.
UNIT_VECTOR_TOLERANCE = 1e-3

Vec3 = Annotated[list[float], Len(3, 3)]


class StrictModel(BaseModel):
    # allow_inf_nan=False: every float of a spec, nested lists and joint maps included, is finite.
    model_config = ConfigDict(extra="forbid", strict=True, frozen=True, allow_inf_nan=False)

#: Bound of every length in a spec (metres): a hand fits in a 1 m cube; anything larger is a
#: unit mistake (millimetres) or a typo.
MAX_LENGTH_M = 1.0
#: Bound of every energy weight: the shipped ones are 1e-3..1; beyond this one term drowns
#: the others and the optimiser diverges.
MAX_ENERGY_WEIGHT = 1e4


def _check_unit(v: list[float], what: str) -> list[float]:
    norm = math.sqrt(sum(c * c for c in v))
    if abs(norm - 1.0) > UNIT_VECTOR_TOLERANCE:
        raise ValueError(f"{what} must be a unit vector (norm 1), got {v} with norm {norm:.4g}")
    return v


class HalfSpace(StrictModel):
    """Keep points with `normal . p >= offset_m`, p in `frame` (a link) at the straight pose."""

    frame: str = Field(description="link whose frame the filter is written in")
    normal: Vec3 = Field(description="direction a (need not be unit)")
    offset_m: float = Field(0.0, ge=-MAX_LENGTH_M, le=MAX_LENGTH_M, description="threshold d in metres")

    @field_validator("normal")
    @classmethod
    def _nonzero(cls, v: list[float]) -> list[float]:
        if all(c == 0 for c in v):
            raise ValueError("normal must not be the zero vector")
        return v


class Facing(StrictModel):
    """Which side of a link is its grasping surface, when it is not the palm direction."""

    frame: str = Field(description="link whose frame `direction` is written in")
    direction: Vec3

    @field_validator("direction")
    @classmethod
    def _unit(cls, v: list[float]) -> list[float]:
        return _check_unit(v, "facing.direction")


class Zone(StrictModel):
    id: int = Field(ge=1, le=NUM_ZONES, description=f"canonical zone id 1..{NUM_ZONES} (docs/zones.md)")
    links: Annotated[list[str], Len(1)] = Field(description="links whose surface this zone covers")
    where: list[HalfSpace] = Field(default_factory=list, description="all must hold")
    facing: Facing | None = Field(None, description="grasping side; default: the palm direction")


class Poses(StrictModel):
    """Named joint configurations, joint name -> radians; each must list every joint."""

    open: dict[str, float]
    straight: dict[str, float] = Field(description="handprint reference pose (fingers extended)")
    canonical: dict[str, float] = Field(description="relaxed, partly curled pose (fingers towards the palm side)")


class EnergyWeights(StrictModel):
    """Weights of the optimisation energy (method.md section 6.5). The defaults are the ones
    both shipped hands use: E_spen and E_rep at 1.0 (the paper: 0.01) measured better on the
    dev bench (docs/results.md, issue 6), so a YAML-onboarded hand starts from them too."""

    dist: float = Field(1.0, ge=0, le=MAX_ENERGY_WEIGHT)
    pen: float = Field(0.5, ge=0, le=MAX_ENERGY_WEIGHT)
    spen: float = Field(1.0, ge=0, le=MAX_ENERGY_WEIGHT, description="paper: 0.01")
    joint: float = Field(1.0, ge=0, le=MAX_ENERGY_WEIGHT)
    rep: float = Field(1.0, ge=0, le=MAX_ENERGY_WEIGHT, description="paper: 0.01")
    wrench: float = Field(1e-3, ge=0, le=MAX_ENERGY_WEIGHT, description="E_wrench, the contact-wrench balance "
                          "(not in the paper; used with the wrench_energy option)")
    touch: float = Field(30.0, ge=0, le=MAX_ENERGY_WEIGHT, description="E_touch, each requested zone's nearest "
                         "point onto the object (not in the paper; the touch_energy option). 30 is the weight the "
                         "benches measured; 10 and 300 passed fewer Shadow palm grasps (docs/results.md)")


class SelfCollision(StrictModel):
    ignore_pairs: list[Annotated[list[str], Len(2, 2)]] = Field(
        default_factory=list, description="link pairs that may overlap (beyond parent-child)"
    )
    min_distance_m: float = Field(
        0.002, gt=0, le=0.02, description="surface samples of two links closer than this = collision"
    )
    spen_margin_m: float = Field(0.025, gt=0, le=MAX_LENGTH_M, description="tau of E_spen: how near two links' slice centres (with "
                                "--centroid-self-penetration, their centroids) may come")


class PoseSampling(StrictModel):
    """Palm-free topology pose heuristic (seed section E), in the palm frame."""

    workspace_centre_m: Vec3
    radius_m: float = Field(gt=0, le=0.5)
    finger_direction: Vec3 = Field([0.0, 0.0, 1.0], description="unit vector in the palm frame from the palm "
                                   "towards the fingertips at the straight pose (validated against the geometry)")
    min_height_m: float = Field(ge=-MAX_LENGTH_M, le=MAX_LENGTH_M,
                                description="minimum height of sub-workspace points along finger_direction")
    palm_clearance_m: float = Field(0.01, ge=0, le=MAX_LENGTH_M)

    @field_validator("finger_direction")
    @classmethod
    def _finger_unit(cls, v: list[float]) -> list[float]:
        return _check_unit(v, "finger_direction")

    @field_validator("workspace_centre_m")
    @classmethod
    def _inside(cls, v: list[float]) -> list[float]:
        if any(abs(c) > MAX_LENGTH_M for c in v):
            raise ValueError(f"must lie within {MAX_LENGTH_M} m of the palm on every axis, got {v}")
        return v


class Squeeze(StrictModel):
    """How the hand closes on the object: the physics check's force-limited closing, and the
    record's squeezed joints (seed section J: contact links pushed towards the object's centre)."""

    distance_m: float = Field(0.01, ge=0, le=0.05, description="squeezed joints: contacts pushed this far inwards")
    contact_force_n: float = Field(5.0, gt=0, le=100, description="force each closing finger presses with "
                                   "(capped by the URDF efforts); 5 N holds 0.98 N at friction 0.6 with margin")
    approach_distance_m: float = Field(0.10, ge=0, le=MAX_LENGTH_M, description="pre-grasp offset back along the palm normal")


class HandprintParams(StrictModel):
    """Which sampled surface counts as the active grasping surface (method.md section 2)."""

    finger_min_cos: float = Field(0.0, ge=-1, lt=1, description="keep finger points whose normal . facing > this")
    palm_min_cos: float = Field(0.3, ge=-1, lt=1, description="same for palm zones; > 0 drops the palm's sides")
    samples_per_cm2: float = Field(100.0, gt=0, le=2000, description="dense surface sampling before FPS")


class EmbodimentSpec(StrictModel):
    schema_version: Literal[1]
    name: str = Field(pattern=r"^[a-z][a-z0-9_-]{0,39}$", description="lower-case id used on the command line")
    version: str
    description: str = ""
    urdf: str = Field(description="path of the URDF, relative to this YAML file, inside its folder")
    palm_link: str
    palm_direction: Vec3 = Field(description="unit vector out of the palm, in the palm link frame")
    joints: Annotated[list[str], Len(1)] = Field(description="actuated joints, in the SDK's joint order")
    frozen_joints: dict[str, float] = Field(default_factory=dict, description="movable URDF joints held fixed")
    poses: Poses
    zones: Annotated[list[Zone], Len(2)]
    energy_weights: EnergyWeights = EnergyWeights()
    self_collision: SelfCollision = SelfCollision()
    pose_sampling: PoseSampling
    squeeze: Squeeze = Squeeze()
    handprint: HandprintParams = HandprintParams()
    checkpoint: str | None = Field(None, description="network weights, relative to this YAML")

    @field_validator("palm_direction")
    @classmethod
    def _unit(cls, v: list[float]) -> list[float]:
        return _check_unit(v, "palm_direction")

    @field_validator("joints")
    @classmethod
    def _unique(cls, v: list[str]) -> list[str]:
        dup = sorted({j for j in v if v.count(j) > 1})
        if dup:
            raise ValueError(f"joints listed twice: {dup}")
        return v

    @model_validator(mode="after")
    def _poses_cover_joints(self) -> "EmbodimentSpec":
        for pose_name in ("open", "straight", "canonical"):
            pose = getattr(self.poses, pose_name)
            missing = [j for j in self.joints if j not in pose]
            extra = [j for j in pose if j not in self.joints]
            if missing or extra:
                raise ValueError(
                    f"poses.{pose_name} must give every joint of `joints` exactly once"
                    + (f"; missing {missing}" if missing else "")
                    + (f"; not in `joints`: {extra}" if extra else "")
                )
        return self

    def zone_ids(self) -> list[int]:
        return sorted({z.id for z in self.zones})
