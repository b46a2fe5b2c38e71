"""Confusion: requested topology -> recognised label -> count of found grasps (ties split)."""

from __future__ import annotations

from cotograsp_sdk.metrics.cells import Cell


def confusion(cells: list[Cell]) -> dict[str, dict[str, float]]:
    table: dict[str, dict[str, float]] = {}
    for c in cells:
        for g in c.grasps:
            rec = g.recognition
            labels = (rec.tied or [rec.label]) if rec is not None else ["none"]
            row = table.setdefault(g.requested_topology, {})
            for label in labels:
                row[label] = row.get(label, 0.0) + 1.0 / len(labels)
    return table
