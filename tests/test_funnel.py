"""The failure funnel: every attempt ends at one stage with one reason, and the counts add up
to the attempts (metrics/funnel.py, physics/outcome.py)."""

from __future__ import annotations

import numpy as np

from cotograsp_sdk.metrics.cells import Cell
from cotograsp_sdk.metrics.funnel import cell_outcomes, funnel, search_blocker
from cotograsp_sdk.physics.outcome import physics_outcome
from cotograsp_sdk.physics.protocol import protocol
from cotograsp_sdk.record import GraspRecord, SimulationRecord
from cotograsp_sdk.synthesis.stats import Stats


def sim(success=False, reason="held", contacts=4, closing_m=0.0) -> SimulationRecord:
    return SimulationRecord(success=success, reason=reason, contacts=contacts, closing_displacement_m=closing_m)


def grasp(outcome: SimulationRecord) -> GraspRecord:
    return GraspRecord(requested_topology="M3", T_palm_objectfile=np.eye(4).tolist(), joints={"j": 0.0},
                       simulation={"strict": outcome})


def test_physics_outcome_classes():
    strict = protocol("strict")
    assert physics_outcome(sim(True), strict) == "held"
    assert physics_outcome(sim(reason="initial penetration 12.0 mm > 10 mm"), strict) == "initial penetration"
    assert physics_outcome(sim(reason="contact force 600 N > 500 N"), strict) == "contact force"
    assert physics_outcome(sim(reason="moved 3.0 cm under -y"), strict) == "moved under -y"
    assert physics_outcome(sim(reason="turned 16 deg"), strict) == "turned"
    # Nothing touching after closing, or the object gone before the first push: the closing lost it.
    assert physics_outcome(sim(reason="moved 5.0 cm under +x", contacts=0), strict) == "lost contact while closing"
    assert physics_outcome(sim(reason="moved 5.0 cm under +x", closing_m=0.03), strict) == "lost contact while closing"


def test_search_blocker_is_the_first_empty_stage_or_the_leakiest():
    assert search_blocker(Cell("h", "o", "M3", 2, (), None)) == "no pose"
    assert search_blocker(Cell("h", "o", "M3", 2, (), Stats(poses=5, label_checks=100))) == "label check"
    s = Stats(poses=5, label_checks=100, label_passed=10, fc_checks=10, fc_passed=0)
    assert search_blocker(Cell("h", "o", "M3", 2, (), s)) == "force closure"
    s = Stats(poses=5, label_checks=100, label_passed=10, fc_checks=10, fc_passed=6, final_checks=6,
              final_penetration=2, final_wrong_topology=4)
    assert search_blocker(Cell("h", "o", "M3", 2, (), s)) == "final check: wrong topology"
    s.label_passed, s.final_passed, s.final_wrong_topology = 60, 1, 3
    assert search_blocker(Cell("h", "o", "M3", 2, (), s)) == "mostly final check: wrong topology"  # 1/6 < 6/10 < 60/100
    s.final_passed, s.closing_checks, s.closing_passed = 3, 3, 0  # every grasp the closing check simulated lost the object
    assert search_blocker(Cell("h", "o", "M3", 2, (), s)) == "closing check"
    s.closing_passed = 1
    assert search_blocker(Cell("h", "o", "M3", 2, (), s)) == "mostly closing check"  # 1/3 < 3/6 < 6/10 ...


def test_outcomes_sum_to_the_attempts():
    s = Stats(poses=8, label_checks=40, label_passed=4, fc_checks=4, fc_passed=0)
    cells = [Cell("h", "o1", "M3", 4, (grasp(sim(True)), grasp(sim(reason="turned 20 deg"))), s),
             Cell("h", "o2", "M3", 4, (), s)]
    one = cell_outcomes(cells[0], "strict")
    assert one == {"held": 1, "physics: turned": 1, "not found: force closure": 2}
    total = funnel(cells, "strict")["all"]
    assert sum(total.values()) == 8 and total["not found: force closure"] == 6
    assert list(total)[0] == "not found: force closure"  # largest first
    per_object = funnel(cells, "strict", key=lambda c: c.object)
    assert sum(per_object["o2"].values()) == 4
