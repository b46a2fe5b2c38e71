"""One work unit: (hand, object, topology) -> N grasps, simulated under some protocols."""

from __future__ import annotations

from dataclasses import asdict, dataclass


@dataclass(frozen=True)
class WorkUnit:
    hand: str
    object_name: str
    object_path: str  # objects/sets.py portable_path: "pybullet_data:objects/mug.obj" or a user's path
    scale: float | None
    target_size_m: float | None
    topology: str
    per: int  # grasps requested
    seed: int
    protocols: tuple[str, ...] = ()  # physics presets to simulate every found grasp under
    ablation: str = "none"  # synthesis/options.py ABLATIONS
    weights: str | None = None  # network checkpoint (None: the hand's own)

    @property
    def key(self) -> str:
        return f"{self.hand}/{self.object_name}/{self.topology}"

    @property
    def relpath(self) -> str:
        """Where its result file lives inside a run folder."""
        return f"units/{self.key}.json"

    def to_dict(self) -> dict:
        return {**asdict(self), "protocols": list(self.protocols)}

    @classmethod
    def from_dict(cls, d: dict) -> "WorkUnit":
        return cls(**{**d, "protocols": tuple(d.get("protocols", ()))})
