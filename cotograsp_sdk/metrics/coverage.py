"""Coverage: the share of (object, topology) cells left after the compatibility filter."""

from __future__ import annotations

from cotograsp_sdk.metrics.cells import Cell
from cotograsp_sdk.metrics.success_rate import compatible


def coverage(cells: list[Cell], protocol: str) -> float:
    return len(compatible(cells, protocol)) / len(cells) if cells else 0.0
