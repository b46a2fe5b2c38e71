"""What one synthesis run tried: pass counts per stage and seconds per stage."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

#: Timed stages, in pipeline order; "recognition" includes the final check.
STAGES = ("pose_sampling", "network", "label_check", "force_closure", "optimisation", "recognition")


@dataclass
class Stats:
    timings_s: dict = field(default_factory=lambda: {k: 0.0 for k in STAGES})
    poses: int = 0
    label_checks: int = 0
    label_passed: int = 0
    fc_checks: int = 0
    fc_passed: int = 0
    final_checks: int = 0
    final_passed: int = 0

    def counts(self) -> dict[str, int]:
        return {k: v for k, v in asdict(self).items() if k != "timings_s"}

    def to_dict(self) -> dict:
        return {**self.counts(), "timings_s": dict(self.timings_s)}

    @classmethod
    def from_dict(cls, d: dict) -> "Stats":
        return cls(**{k: v for k, v in d.items() if k in cls.__dataclass_fields__})
