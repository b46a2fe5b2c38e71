"""H: how evenly a metric spreads over the topologies (H_SR, H_TC)."""

from __future__ import annotations

import math


def normalised_entropy(values: dict[str, float], num_topologies: int) -> float:
    """H = -sum f ln f / ln M with f = values normalised to sum 1 (0 when all are 0)."""
    total = sum(values.values())
    if total <= 0 or num_topologies < 2:
        return 0.0
    h = -sum((v / total) * math.log(v / total) for v in values.values() if v > 0)
    return max(0.0, h / math.log(num_topologies))  # (never -0.0)
