"""The grasp record: one synthesised grasp with every frame named, and the grasp file that
holds a run of them (docs/grasp_file.md). Synthesis returns records; the CLI, the bench,
the dataset, its loader and the renderers read them; nothing passes grasp dicts around.

Frames (metres, 4x4 homogeneous, `T_<to>_<from>`):
    palm        the hand's palm frame (hand.md; every pose of the pipeline is in it)
    objectfile  the object's own file frame after its `scale` (what a user's mesh tool shows)
    objectcentred  the file frame moved to the mesh's centre; synthesis works in it.
                `GraspObject.T_original_centred` is T_objectfile_objectcentred.
A record stores only T_palm_objectfile; `T_palm_objectcentred(obj)` derives the other.
"""

from __future__ import annotations

import math
from typing import Annotated, Literal

import numpy as np
from annotated_types import Len
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from cotograsp_sdk.errors import CotoError

FORMAT = "cotograsp-grasps"
#: 2: frames named (T_palm_objectfile), typed and validated records. 1 is still read.
FORMAT_VERSION = 2
READABLE_VERSIONS = (1, 2)
#: A homogeneous matrix's rotation block may differ from orthonormal by this much (unitless):
#: float32 optimiser output written with 6+ digits is orthonormal to ~1e-6.
ROTATION_TOLERANCE = 1e-3
#: Joint values may lie this far outside the URDF limits (radians): float32 clamping rounds.
JOINT_LIMIT_TOLERANCE_RAD = 1e-3
#: How many validation problems a message lists before "... and N more".
MAX_PROBLEMS_SHOWN = 6

Finite = Annotated[float, Field(allow_inf_nan=False)]
Row4 = Annotated[list[Finite], Len(4, 4)]


class RecordModel(BaseModel):
    # strict: a joint given as the string "0.1" is refused, not coerced; unknown keys are typos.
    model_config = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False)


def _homogeneous(rows: list[list[float]]) -> list[list[float]]:
    M = np.asarray(rows, dtype=float)
    if not np.allclose(M[3], [0, 0, 0, 1], atol=1e-9):
        raise ValueError(f"last row must be [0, 0, 0, 1], got {M[3].tolist()}")
    R = M[:3, :3]
    with np.errstate(over="ignore", invalid="ignore"):  # a huge entry overflows: not a rotation either way
        bad = not np.allclose(R @ R.T, np.eye(3), atol=ROTATION_TOLERANCE) or np.linalg.det(R) < 0
    if bad:
        raise ValueError("the upper-left 3x3 block is not a rotation (orthonormal, det +1)")
    return rows


Matrix4 = Annotated[list[Row4], Len(4, 4)]
JointValues = dict[str, Finite]  # radians by URDF joint name


class RecognitionRecord(RecordModel):
    """What the recogniser (topology/recognition.py) read from the grasp's contacts."""

    label: str  # a topology id, "unknown" or "none"
    score: Finite
    tied: list[str] = []  # every id sharing the best score (the tie policy: docs/metrics.md)
    observed_zones: list[int] = []
    scores: dict[str, Finite] = {}


class SimulationRecord(RecordModel):
    """One physics check (physics/simulate.py SimResult) under one protocol."""

    success: bool
    reason: str
    displacement_m: dict[str, Finite] = {}  # per disturbance direction, up to the first failing one
    rotation_deg: dict[str, Finite] = {}
    max_contact_force_n: Finite = 0.0
    penetration_m: Finite = 0.0
    contacts: int = 0
    pregrasp_opening: Finite = 0.0
    closing_fingers: int = 0  # fingers the force-limited closing moved onto the object
    touching_fingers: int = 0  # fingers (thumb included) touching the object before the first push
    approach_displacement_m: Finite = 0.0  # the object moved this far (placed -> grasp reached)
    closing_displacement_m: Finite = 0.0  # ... and this far by the end of closing, before any push
    closed_joints: list[Finite] = []  # radians, spec joint order, after closing and settling
    # Coulomb friction of each hand-object contact; None in files written before 2026-12-21,
    # whose contacts had the square of the protocol's friction (physics/simulate.py HAND_FRICTION).
    contact_friction: Finite | None = None
    closing: str | None = None  # "balanced", "force" or "squeeze" (physics/protocol.py); None before 2026-12-21
    held_s: dict[str, Finite] = {}  # per direction, simulated seconds its hold ran ({}: files before 2026-12-25)
    wall_s: Finite = 0.0


class Checks(RecordModel):
    """Synthesis checks this grasp passed (None: that check was switched off)."""

    label_check: bool | None = None
    force_closure: bool | None = None
    final_check: bool | None = None
    closing_check: bool | None = None  # the closing, simulated under strict, kept the object


class GraspRecord(RecordModel):
    requested_topology: str
    T_palm_objectfile: Matrix4  # object file frame (scaled) -> palm, after pose refinement
    joints: JointValues  # the grasp
    squeezed_joints: JointValues | None = None  # the closing motion's goal (execution aid)
    pregrasp_joints: JointValues | None = None  # the hand's open pose
    T_palm_objectfile_approach: Matrix4 | None = None  # the palm backed off along its normal
    pose_refinement_m: Finite | None = None
    energy: dict[str, Finite] = {}
    energy_total: Finite | None = None
    start: str | None = None
    optimiser_iterations: int | None = None
    checks: Checks = Checks()
    predicted_zones: list[int] = []
    resamples: int | None = None
    # Where the zone contacts came from: the network's draw, or the template zones projected onto
    # the object (the no-network baseline, or SynthesisOptions.template_fallback). None: older files.
    contacts_from: Literal["network", "template"] | None = None
    recognition: RecognitionRecord | None = None
    max_penetration_mm: Finite = Field(0.0, ge=0)  # deepest handprint point inside the mesh (SDF)
    physics_penetration_mm: Finite | None = None  # ... inside the convex parts PyBullet collides with
    engine_penetration_mm: Finite | None = None  # PyBullet's own deepest hand-object overlap
    engine_self_overlap_mm: Finite | None = None  # ... and between the hand's own links
    contact_imbalance: Finite | None = None  # 0..1, synthesis/stability.py: 0 = the contacts' pushes cancel
    contact_closure: Finite | None = None  # Ferrari-Canny of the per-finger contacts at friction 0.6; -1: not in force closure
    fingers_in_reach: int | None = Field(None, ge=0)  # fingers within the physics closing's reach (synthesis/stability.py)
    closing_balanced: bool | None = None  # the closing's fingers can press in balance at friction 0.6 (physics/closing_forces.py)
    closing_contacts: int | None = None  # hand-object contact points after the closing check's settling (None: not checked)
    simulation: dict[str, SimulationRecord] = {}  # protocol name -> outcome

    @field_validator("T_palm_objectfile", "T_palm_objectfile_approach")
    @classmethod
    def homogeneous(cls, v):
        return v if v is None else _homogeneous(v)

    def q(self, hand, which: str = "joints") -> np.ndarray:
        """(D,) radians in `hand.spec.joints` order; `which`: joints, squeezed_joints or pregrasp_joints
        (the grasp's joints when that entry is absent)."""
        values = getattr(self, which) or self.joints
        return np.array([values[j] for j in hand.spec.joints], dtype=float)

    def T_palm_objectcentred(self, obj) -> np.ndarray:
        """(4, 4) the object's centred frame -> palm, for `obj` (a GraspObject of this record's object)."""
        return np.asarray(self.T_palm_objectfile) @ obj.T_original_centred

    def held(self, protocol: str) -> bool:
        sim = self.simulation.get(protocol)
        return bool(sim and sim.success)

    def recognised_as_requested(self) -> bool:
        return self.recognition is not None and self.requested_topology in self.recognition.tied

    def check_joints(self, hand, where: str) -> list[str]:
        """Problems with this record's joint entries on `hand` (missing, unknown, out of limits)."""
        problems = []
        lower, upper = hand.model.lower.tolist(), hand.model.upper.tolist()
        for key in ("joints", "squeezed_joints", "pregrasp_joints"):
            values = getattr(self, key)
            if values is None:
                continue
            missing = [j for j in hand.spec.joints if j not in values]
            unknown = [j for j in values if j not in hand.spec.joints and j not in hand.model.mimic]
            if missing:
                problems.append(f"{where}.{key}: missing {', '.join(map(repr, missing))}")
            if unknown:
                problems.append(f"{where}.{key}: unknown {', '.join(map(repr, unknown))} "
                                f"(hand {hand.name} has {', '.join(hand.spec.joints)})")
            for j, lo, hi in zip(hand.spec.joints, lower, upper):
                v = values.get(j)
                if v is not None and not (lo - JOINT_LIMIT_TOLERANCE_RAD <= v <= hi + JOINT_LIMIT_TOLERANCE_RAD):
                    problems.append(f"{where}.{key}.{j}: {v} rad is outside the joint limits [{lo:.4f}, {hi:.4f}]")
            if not missing:  # <mimic> followers, where given, agree with their leaders
                expected = hand.model.coupled_values(np.array([values[j] for j in hand.spec.joints]))
                for j, v in values.items():
                    if j in expected and abs(v - expected[j]) > JOINT_LIMIT_TOLERANCE_RAD:
                        m = hand.model.mimic[j]
                        problems.append(f"{where}.{key}.{j}: {v} does not follow {m.leader!r} "
                                        f"({m.multiplier} x {m.leader} + {m.offset} = {expected[j]:.5f})")
        return problems


class GraspedObject(RecordModel):
    """The object a grasp file's records grasp (objects/sets.py ObjectRef is a set's entry)."""

    path: str = Field(min_length=1)  # absolute, or relative to the grasp file
    scale: Annotated[Finite, Field(gt=0)] | None = None


class GraspFile(RecordModel):
    """A grasp file: one hand, one object, a list of records, and the run that made them."""

    format: Literal["cotograsp-grasps"] = FORMAT
    format_version: Literal[2] = FORMAT_VERSION
    hand: str
    object: GraspedObject
    grasps: list[GraspRecord]
    # Written by `coto grasp` (absent in files written by other tools):
    requested_topology: str | None = None
    requested: int | None = None
    found: int | None = None
    seed: int | None = None
    sdk_version: str | None = None
    checkpoint: str | None = None
    checkpoint_commit: str | None = None
    options: dict | None = None  # synthesis/options.py SynthesisOptions, as given
    stats: dict[str, int] | None = None  # stage pass counts (synthesis/stats.py)
    timings_s: dict[str, Finite] | None = None


def upgrade_v1(data: dict) -> dict:
    """A version-1 file's dict in version-2 terms (v1 named the object-file frame T_palm_object)."""
    out = dict(data, format_version=FORMAT_VERSION)
    grasps = data.get("grasps")
    if isinstance(grasps, list):
        out["grasps"] = [_rename(g, V1_NAMES) for g in grasps]
    return out


def _rename(g, names: dict) -> object:
    return {names.get(k, k): v for k, v in g.items()} if isinstance(g, dict) else g


def problems_of(err: ValidationError) -> list[str]:
    """One line per pydantic error: `grasps[3].joints.joint_4.0: not a number (got 'abc')`."""
    out = []
    for e in err.errors():
        where = ""
        for part in e["loc"]:
            where += f"[{part}]" if isinstance(part, int) else (f".{part}" if where else str(part))
        out.append(f"{where or '<root>'}: {_say(e)}")
    return out


def _say(e: dict) -> str:
    kind, got = e["type"], e.get("input")
    shown = repr(got) if not isinstance(got, (dict, list)) else type(got).__name__
    if len(shown) > 40:
        shown = shown[:37] + "..."
    if kind == "missing":
        return "missing"
    if kind == "extra_forbidden":
        return "unknown key"
    if kind in ("float_type", "float_parsing", "int_type", "int_parsing", "int_from_float"):
        what = "an integer" if kind.startswith("int") else "a number"
        return f"not {what} (got {shown})"
    if kind == "finite_number":
        return f"{'NaN' if isinstance(got, float) and math.isnan(got) else 'infinite'}; a finite number is needed"
    if kind == "dict_type":
        return f"must be an object of name: value (got {shown})"
    if kind in ("model_type", "model_attributes_type"):
        return f"must be an object {{...}} (got {shown})"
    if kind == "list_type":
        return f"must be a list (got {shown})"
    if kind in ("string_type", "bool_type"):
        return f"must be {'text' if kind == 'string_type' else 'true or false'} (got {shown})"
    if kind in ("too_short", "too_long"):
        return f"wrong length: {e['msg'].split(',', 1)[-1].strip()}"
    if kind == "literal_error":
        return f"{shown} is not valid; expected {e['ctx'].get('expected')}"
    return str(e["msg"]).removeprefix("Value error, ")


def describe(err: ValidationError) -> str:
    problems = problems_of(err)
    extra = len(problems) - MAX_PROBLEMS_SHOWN
    shown = problems[:MAX_PROBLEMS_SHOWN] + ([f"... and {extra} more"] if extra > 0 else [])
    return "; ".join(shown)


V1_NAMES = {"T_palm_object": "T_palm_objectfile", "T_palm_object_approach": "T_palm_objectfile_approach"}


def parse_records(items, where: str) -> list[GraspRecord]:
    """Records from a list of dicts (a bench cell's or dataset task's "grasps"; v1 names are
    read too), with messages naming `where` and the grasp's index."""
    if not isinstance(items, list):
        raise CotoError(f"{where}: grasps must be a list (got {type(items).__name__})")
    out = []
    for i, g in enumerate(items):
        try:
            out.append(GraspRecord.model_validate(_rename(g, V1_NAMES)))
        except ValidationError as err:
            raise CotoError(f"{where}: grasps[{i}].{describe(err)}") from None
    return out
