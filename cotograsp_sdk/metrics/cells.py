"""The metrics' input: one (hand, object, topology) cell of attempts and what came of them."""

from __future__ import annotations

from dataclasses import dataclass

from cotograsp_sdk.record import GraspRecord
from cotograsp_sdk.synthesis.stats import Stats


@dataclass(frozen=True)
class Cell:
    hand: str
    object: str
    topology: str  # the requested topology id
    requested: int  # attempts: grasps asked for (grasps not found count as failed attempts)
    grasps: tuple[GraspRecord, ...]  # the grasps found (at most `requested`)
    stats: Stats | None = None  # what synthesis tried (None: synthesis raised before counting)
    convexity: float | None = None  # object volume / hull volume

    def held(self, protocol: str) -> int:
        return sum(g.held(protocol) for g in self.grasps)


def group_by(cells, key) -> dict:
    out: dict = {}
    for c in cells:
        out.setdefault(key(c), []).append(c)
    return out


def cell_from_result(result: dict, where: str = "unit result") -> Cell:
    """A Cell from a run engine unit result (engine/execute.py); its records are validated."""
    from cotograsp_sdk.record import parse_records

    u = result["unit"]
    syn = result.get("synthesis") or {}
    stats = Stats.from_dict(syn["stats"]) if syn.get("stats") else None
    return Cell(hand=u["hand"], object=u["object_name"], topology=u["topology"], requested=u["per"],
                grasps=tuple(parse_records(result.get("grasps", []), where)), stats=stats,
                convexity=(result.get("object") or {}).get("convexity"))
