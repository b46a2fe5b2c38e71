"""The failure funnel: for every attempt (a requested grasp), the stage and reason it ended.

An attempt that found a grasp ends in the physics check (physics/outcome.py: held, or why
not). The attempts of a cell that found nothing end at the stage that blocked its search:
the first stage no candidate passed; when every stage passed some, the one that lost the
largest share ("mostly ..."); the final check is split by its first failing test."""

from __future__ import annotations

from collections import Counter

from cotograsp_sdk.metrics.cells import Cell, group_by
from cotograsp_sdk.physics.outcome import HELD, physics_outcome
from cotograsp_sdk.physics.protocol import protocol as get_protocol

NO_POSE = "no pose"
LABEL_CHECK = "label check"
FORCE_CLOSURE = "force closure"
FINAL_PREFIX = "final check: "
CLOSING_CHECK = "closing check"
#: Final-check refusal counters of Stats and their funnel names.
FINAL_REASONS = (("final_wrong_topology", "wrong topology"), ("final_penetration", "penetration"),
                 ("final_self_overlap", "self-overlap"))
NOT_SIMULATED = "found, not simulated"
PHYSICS_PREFIX = "physics: "  # a found grasp that did not hold, + physics/outcome.py's class
NOT_FOUND_PREFIX = "not found: "  # + the stage that blocked the search


def search_blocker(cell: Cell) -> str:
    """The stage that ended the search of a cell's attempts that found no grasp."""
    s = cell.stats
    if s is None or s.poses == 0:
        return NO_POSE
    final = FINAL_PREFIX + max(FINAL_REASONS, key=lambda r: getattr(s, r[0]))[1]
    stages = [(LABEL_CHECK, s.label_passed, s.label_checks), (FORCE_CLOSURE, s.fc_passed, s.fc_checks),
              (final, s.final_passed, s.final_checks), (CLOSING_CHECK, s.closing_passed, s.closing_checks)]
    ran = [(name, passed, checked) for name, passed, checked in stages if checked]
    for name, passed, _ in ran:
        if passed == 0:
            return name
    if not ran:
        return NO_POSE
    return "mostly " + min(ran, key=lambda r: r[1] / r[2])[0]


def cell_outcomes(cell: Cell, protocol: str) -> Counter:
    """outcome -> attempts of one cell under `protocol` (sums to cell.requested)."""
    proto = get_protocol(protocol)
    out: Counter = Counter()
    for g in cell.grasps:
        sim = g.simulation.get(protocol)
        outcome = physics_outcome(sim, proto) if sim else NOT_SIMULATED
        out[outcome if outcome in (HELD, NOT_SIMULATED) else PHYSICS_PREFIX + outcome] += 1
    missing = cell.requested - len(cell.grasps)
    if missing > 0:
        out[NOT_FOUND_PREFIX + search_blocker(cell)] += missing
    return out


def funnel(cells: list[Cell], protocol: str, key=None) -> dict[str, dict[str, int]]:
    """key(cell) -> {outcome: attempts}, largest first; key defaults to one row "all"."""
    key = key or (lambda c: "all")
    rows = {}
    for k, group in group_by(cells, key).items():
        total: Counter = Counter()
        for c in group:
            total.update(cell_outcomes(c, protocol))
        rows[k] = dict(total.most_common())
    return rows
