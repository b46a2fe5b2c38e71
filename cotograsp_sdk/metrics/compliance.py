"""TC: attempts that held and were recognised as the requested topology (ties split)."""

from __future__ import annotations

from cotograsp_sdk.metrics.cells import Cell, group_by
from cotograsp_sdk.metrics.credit import topology_credit


def tc_per_topology(cells: list[Cell], protocol: str) -> dict[str, float]:
    """Per requested topology: sum of the held grasps' credit over all its attempts."""
    out = {}
    for topology, cs in group_by(cells, lambda c: c.topology).items():
        attempts = sum(c.requested for c in cs)
        credit = sum(topology_credit(g) for c in cs for g in c.grasps if g.held(protocol))
        out[topology] = credit / attempts if attempts else 0.0
    return out


def tc(cells: list[Cell], protocol: str) -> float:
    """Mean over requested topologies of tc_per_topology (method.md section 7)."""
    per = tc_per_topology(cells, protocol)
    return sum(per.values()) / len(per) if per else 0.0


def tc_before_physics(cells: list[Cell], of: str = "found") -> float:
    """Credit of the found grasps before simulation, over the grasps found (of="found") or
    over all attempts (of="requested")."""
    credit = sum(topology_credit(g) for c in cells for g in c.grasps)
    n = sum(len(c.grasps) for c in cells) if of == "found" else sum(c.requested for c in cells)
    return credit / n if n else 0.0
