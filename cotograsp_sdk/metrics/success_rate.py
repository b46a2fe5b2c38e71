"""SR: the share of attempts whose grasp held in the physics check."""

from __future__ import annotations

from cotograsp_sdk.metrics.cells import Cell, group_by


def sr_all_attempts(cells: list[Cell], protocol: str) -> float:
    """Held grasps over all attempts (pooled)."""
    attempts = sum(c.requested for c in cells)
    return sum(c.held(protocol) for c in cells) / attempts if attempts else 0.0


def cell_sr(cell: Cell, protocol: str) -> float:
    return cell.held(protocol) / cell.requested if cell.requested else 0.0


def compatible(cells: list[Cell], protocol: str) -> list[Cell]:
    """The geometric compatibility filter (method.md section 7): cells whose SR is above 0."""
    return [c for c in cells if cell_sr(c, protocol) > 0]


def sr_per_topology(cells: list[Cell], protocol: str) -> dict[str, float]:
    """Per requested topology: mean SR over its compatible cells (0 when it has none, so a
    topology that never holds pulls the average down instead of vanishing from it)."""
    out = {}
    for topology, cs in group_by(cells, lambda c: c.topology).items():
        ok = compatible(cs, protocol)
        out[topology] = sum(cell_sr(c, protocol) for c in ok) / len(ok) if ok else 0.0
    return out


def sr_per_topology_avg(cells: list[Cell], protocol: str) -> float:
    """The paper's SR: the mean of sr_per_topology."""
    per = sr_per_topology(cells, protocol)
    return sum(per.values()) / len(per) if per else 0.0


#: Convexity bands (volume / hull volume) of the "SR retained" metric: convex objects above
#: CONVEX_MIN, clearly non-convex ones (mugs, bowls) below NONCONVEX_MAX.
CONVEX_MIN, NONCONVEX_MAX = 0.9, 0.4


def sr_by_convexity(cells: list[Cell], protocol: str) -> dict[str, float | None]:
    """Mean cell SR on convex and on non-convex objects, and their ratio (SR retained)."""
    def mean(cs):
        return sum(cell_sr(c, protocol) for c in cs) / len(cs) if cs else None

    convex = mean([c for c in cells if c.convexity is not None and c.convexity > CONVEX_MIN])
    nonconvex = mean([c for c in cells if c.convexity is not None and c.convexity < NONCONVEX_MAX])
    return {"SR_convex": convex, "SR_nonconvex": nonconvex,
            "SR_retained_convex_to_nonconvex": nonconvex / convex if convex and nonconvex is not None else None}


def sr_per_object(cells: list[Cell], protocol: str) -> dict[str, float]:
    return {o: sum(cell_sr(c, protocol) for c in cs) / len(cs) for o, cs in group_by(cells, lambda c: c.object).items()}
