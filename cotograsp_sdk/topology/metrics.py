"""Topology metrics over many attempts (method.md section 7): TC, entropies, confusion."""

from __future__ import annotations

import math
from collections import defaultdict

from cotograsp_sdk.topology.recognition import Recognition


def topology_compliance(attempts: list[tuple[str, Recognition]]) -> tuple[float, dict[str, float]]:
    """TC: mean over requested topologies of the share of attempts recognised as requested.

    Args:
        attempts: (requested id, recognition) per grasp attempt.
    Returns:
        (TC, TC per requested topology), fractions in [0, 1].
    """
    credit: dict[str, list[float]] = defaultdict(list)
    for requested, rec in attempts:
        credit[requested].append(rec.credit(requested))
    per = {m: sum(v) / len(v) for m, v in credit.items()}
    return (sum(per.values()) / len(per) if per else 0.0), per


def normalised_entropy(values: dict[str, float], num_topologies: int) -> float:
    """H = -sum f ln f / ln M with f = values normalised to sum 1 (0 when all are 0)."""
    total = sum(values.values())
    if total <= 0 or num_topologies < 2:
        return 0.0
    h = -sum((v / total) * math.log(v / total) for v in values.values() if v > 0)
    return max(0.0, h / math.log(num_topologies))  # (never -0.0)


def confusion(attempts: list[tuple[str, Recognition]]) -> dict[str, dict[str, float]]:
    """requested -> {effective label -> count}; tied recognitions split their count."""
    table: dict[str, dict[str, float]] = defaultdict(lambda: defaultdict(float))
    for requested, rec in attempts:
        labels = rec.tied or [rec.label]
        for label in labels:
            table[requested][label] += 1.0 / len(labels)
    return {k: dict(v) for k, v in table.items()}
