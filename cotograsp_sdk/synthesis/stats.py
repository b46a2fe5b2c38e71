"""What one synthesis run tried: pass counts per stage and seconds per stage."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

#: Timed stages, in pipeline order; "recognition" includes the final check.
STAGES = ("pose_sampling", "network", "label_check", "force_closure", "optimisation", "recognition", "closing_check")


@dataclass
class Stats:
    timings_s: dict = field(default_factory=lambda: {k: 0.0 for k in STAGES})
    poses: int = 0
    label_checks: int = 0
    label_passed: int = 0
    fc_checks: int = 0
    fc_passed: int = 0
    # Poses where no network draw passed the label check and the template's zones were tried
    # (SynthesisOptions.template_fallback); their force-closure checks are in fc_checks.
    template_fallbacks: int = 0
    final_checks: int = 0
    final_passed: int = 0
    # Why the final check refused an optimised grasp (the first failing test, in this order):
    final_wrong_topology: int = 0  # not recognised as the requested topology
    final_penetration: int = 0  # a hand point deeper than FINAL_MAX_PENETRATION_M in the object
    final_self_overlap: int = 0  # two hand links overlap more than FINAL_MAX_SELF_OVERLAP_M
    # Grasps that passed the final check and had their closing simulated (the closing_check
    # option), and those whose closing kept the object:
    closing_checks: int = 0
    closing_passed: int = 0
    # Of those the closing lost, the ones it left untouched: never returned, even as a last resort.
    closing_untouched: int = 0
    # Of those it kept, the ones set aside for too few contact points (SynthesisOptions.closing_min_contacts).
    closing_few_contacts: int = 0

    def refused(self, wrong_topology: bool, penetrating: bool, self_overlapping: bool) -> None:
        """Count one final-check refusal under its first failing test."""
        if wrong_topology:
            self.final_wrong_topology += 1
        elif penetrating:
            self.final_penetration += 1
        elif self_overlapping:
            self.final_self_overlap += 1

    def counts(self) -> dict[str, int]:
        return {k: v for k, v in asdict(self).items() if k != "timings_s"}

    def to_dict(self) -> dict:
        return {**self.counts(), "timings_s": dict(self.timings_s)}

    @classmethod
    def from_dict(cls, d: dict) -> "Stats":
        return cls(**{k: v for k, v in d.items() if k in cls.__dataclass_fields__})
