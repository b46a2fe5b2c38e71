"""Per-stage pass rates and seconds: what synthesis tried and where it lost candidates."""

from __future__ import annotations

from cotograsp_sdk.metrics.cells import Cell
from cotograsp_sdk.synthesis.stats import STAGES

#: (rate name, passed counter, checked counter) of Stats.
PASS_RATES = (("label_check", "label_passed", "label_checks"), ("force_closure", "fc_passed", "fc_checks"),
              ("final_check", "final_passed", "final_checks"), ("closing_check", "closing_passed", "closing_checks"))


def pass_rates(cells: list[Cell]) -> dict[str, float | None]:
    """Passed / checked per stage over all cells (None where a stage never ran)."""
    out = {}
    for name, passed, checked in PASS_RATES:
        n = sum(getattr(c.stats, checked) for c in cells if c.stats)
        out[name] = sum(getattr(c.stats, passed) for c in cells if c.stats) / n if n else None
    return out


def found_rate(cells: list[Cell]) -> float:
    requested = sum(c.requested for c in cells)
    return sum(len(c.grasps) for c in cells) / requested if requested else 0.0


def stage_seconds_per_grasp(cells: list[Cell]) -> dict[str, float]:
    """Seconds per found grasp by stage; the time of searches that found nothing counts, as a
    user waiting for them would see it (simulation excluded)."""
    found = max(1, sum(len(c.grasps) for c in cells))
    return {k: sum(c.stats.timings_s.get(k, 0.0) for c in cells if c.stats) / found for k in STAGES}
