"""What a user may change about grasp synthesis: one validated model. `coto grasp` reads its
flags' defaults and help text from here, and every record stores the options it was made with."""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationInfo, field_validator

from cotograsp_sdk.device import DEVICE_PATTERN

#: z draws per pose before a new pose is sampled (paper: up to 20 resamples).
DEFAULT_RESAMPLE_BUDGET = 20
#: Poses tried per requested grasp before the run gives up on it. 30, not 10: with the closing
#: check, a search whose 10 poses gave no grasp the closing kept returned one it lost (Shadow:
#: 60 of 200 on the first 10 dev objects x every topology, 33 of them untouched, none of which
#: held under strict). At 30 on those cells: strict 58.1 -> 71.9 % (Shadow), 84.0 -> 87.5 %
#: (Allegro), found 200 -> 210 and 196 -> 199; searches that find their grasps early stop as
#: before (docs/results.md).
DEFAULT_POSE_BUDGET = 30


class SynthesisOptions(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, strict=True)

    label_check: bool = Field(True, description="label-consistency check of the network's zones (Eq. 14)")
    force_closure: bool = Field(True, description="force-closure check of the zone contacts before optimisation")
    final_check: bool = Field(True, description="keep only optimised grasps that read as the requested topology, "
                                                "penetrate <= 5 mm and have no self-overlap > 2 mm")
    stable_targets: bool = Field(True, description="per zone, the predicted point that best balances the contact "
                                                   "wrenches as its target (not the paper's barycentre)")
    wrench_energy: bool = Field(False, description="add E_wrench (the balance of the contacts' normal forces and "
                                                   "torques, one push per hand part; weight from the hand's "
                                                   "energy_weights.wrench) to the optimisation energy")
    touch_energy: bool = Field(True, description="E_touch: each requested zone's nearest point pulled to 2 mm from "
                                                 "the object (weight: the hand's energy_weights.touch), as the final "
                                                 "check's recogniser asks")
    sliced_self_penetration: bool = Field(True, description="E_spen between 8 slice centres along each link, not "
                                                            "one centroid per link (the paper's), which missed links "
                                                            "overlapping at their ends (kinematics/surface.py)")
    closing_check: bool = Field(True, description="simulate each grasp that passes the final check through the "
                                                  "physics check's approach, closing and settling under the strict "
                                                  "preset (no pushes); grasps the closing keeps (still touched, "
                                                  "moved < 2 cm) come first, those it lost with the hand still "
                                                  "touching only when the search ends with too few "
                                                  "(checks.closing_check False), those it left untouched never; "
                                                  "0.2-0.6 s per grasp checked. First 10 dev "
                                                  "objects x every topology: strict SR 71.0 -> 84.0 % (Allegro), "
                                                  "40.5 -> 58.1 % (Shadow), the same grasps found; 19 % (Allegro) "
                                                  "and 59 % (Shadow) more time per grasp (docs/results.md); not "
                                                  "in the paper")
    closing_min_contacts: int = Field(0, ge=0, le=1000, description="with the closing check: a grasp whose closing "
                                      "kept the object with fewer hand-object contact points than this (PyBullet's, "
                                      "after settling; the record's closing_contacts) is set aside and returned only "
                                      "when the search ends with too few, before the grasps the closing lost; 0: off. "
                                      "On the dev x 4 records, kept grasps with 1-3 points held 69.5 % (Allegro) and "
                                      "29.0 % (Shadow) under strict, the rest 92.0 % and 78.3 % (docs/results.md; "
                                      "as an option not measured yet)")

    @field_validator("closing_min_contacts")
    @classmethod
    def _counted_by_the_closing_check(cls, v: int, info: ValidationInfo) -> int:
        if v and not info.data.get("closing_check", True):
            raise ValueError("the closing check counts the contact points, and it is off (--no-closing-check); "
                             "drop one of the two")
        return v

    rank_by_balance: bool = Field(True, description="keep the optimised grasps whose contacts balance best "
                                                    "(synthesis/stability.py), not the first that pass")
    rank_by_closure: bool = Field(False, description="rank the grasps whose per-finger contacts are in force closure "
                                                     "at friction 0.6 first, then by balance (synthesis/stability.py; "
                                                     "measured neutral, so off)")
    rank_by_closing_balance: bool = Field(False, description="rank first the grasps whose closing fingers can press "
                                                             "the object in balance at friction 0.6 (the physics "
                                                             "check's own contacts, physics/closing_forces.py), then "
                                                             "by balance")
    rank_by_reach: bool = Field(False, description="rank the grasps with more fingers within the physics closing's "
                                                   "2 cm first, then by balance (synthesis/stability.py)")
    whole_surface_penetration: bool = Field(True, description="E_pen over every link's whole surface, not only the "
                                                              "handprint's grasping side (which PyBullet's backs and "
                                                              "sides of the links went into)")
    opposition_poses: bool = Field(False, description="palm-free topologies on two or more fingers: place the "
                                                      "object between those fingers' zones and start the optimiser "
                                                      "from that configuration too (synthesis/pose_sampling.py)")
    refine_pose: bool = Field(True, description="let the optimiser move the object a little (2 cm, 0.2 rad)")
    use_network: bool = Field(True, description="False: the no-network baseline (template zones projected onto the object)")
    template_fallback: bool = Field(False, description="a pose where none of the network's draws passes the label "
                                                       "check tries the template zones projected onto the object "
                                                       "(the no-network contacts) once")
    network: Literal["hand", "universal"] = Field(
        "hand", description="which contact network: the hand's own (else one it shares with an installed hand, else "
                            "the universal one), or the universal network trained across hands (network/universal.py)")
    resample_budget: int = Field(DEFAULT_RESAMPLE_BUDGET, ge=1, le=1000, description="network samples per pose (paper: 20)")
    pose_budget: int = Field(DEFAULT_POSE_BUDGET, ge=1, le=10_000, description="poses tried per requested grasp")
    device: str = Field("cpu", pattern=DEVICE_PATTERN,
                        description="where the network and the optimiser (FK, energy, SDF lookups) run: cpu, cuda or "
                                    "cuda:N; pose sampling, force closure, recognition and PyBullet stay on the CPU")
    starts: tuple[Literal["canonical", "open", "straight"], ...] = Field(
        ("canonical", "open"), min_length=1, description="initial joint configurations; the best optimised one is kept")


#: The benchmark's ablations: name -> the options that differ from the defaults.
ABLATIONS: dict[str, dict] = {
    "none": {},
    "no-label-check": {"label_check": False},
    "no-force-closure": {"force_closure": False},
    "no-network": {"use_network": False},
    "template-fallback": {"template_fallback": True},
    "universal-network": {"network": "universal"},
    "no-stable-targets": {"stable_targets": False},
    "wrench-energy": {"wrench_energy": True},
    "no-closing-check": {"closing_check": False},
    "pose-budget-10": {"pose_budget": 10},  # the default until 2026-12-25
    "closing-min-contacts-4": {"closing_min_contacts": 4},
    "no-touch-energy": {"touch_energy": False},
    "no-balance-ranking": {"rank_by_balance": False},
    "closure-ranking": {"rank_by_closure": True},
    "reach-ranking": {"rank_by_reach": True},
    "closing-balance-ranking": {"rank_by_closing_balance": True},
    "handprint-penetration": {"whole_surface_penetration": False},
    "opposition-poses": {"opposition_poses": True},
    "centroid-spen": {"sliced_self_penetration": False},
}


def ablation_options(name: str) -> SynthesisOptions:
    from cotograsp_sdk.errors import UnknownNameError

    if name not in ABLATIONS:
        raise UnknownNameError(f"unknown ablation {name!r}; valid: {', '.join(ABLATIONS)}")
    return SynthesisOptions(**ABLATIONS[name])
