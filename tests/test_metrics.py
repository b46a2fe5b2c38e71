"""The metrics module on a small fixed set of cells whose expected values are computed by
hand below (the tie policy: a k-way tie counts 1/k)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cotograsp_sdk.metrics.cells import Cell
from cotograsp_sdk.metrics.compliance import tc, tc_before_physics, tc_per_topology
from cotograsp_sdk.metrics.confusion import confusion
from cotograsp_sdk.metrics.coverage import coverage
from cotograsp_sdk.metrics.credit import topology_credit
from cotograsp_sdk.metrics.diversity import diversity
from cotograsp_sdk.metrics.entropy import normalised_entropy
from cotograsp_sdk.metrics.stage_rates import found_rate, pass_rates, stage_seconds_per_grasp
from cotograsp_sdk.metrics.success_rate import sr_all_attempts, sr_per_topology, sr_per_topology_avg
from cotograsp_sdk.metrics.summary import summarise
from cotograsp_sdk.record import GraspRecord
from cotograsp_sdk.synthesis.stats import Stats


def grasp(requested: str, tied: list[str], held: bool, x: float = 0.0) -> GraspRecord:
    T = np.eye(4)
    T[0, 3] = x
    return GraspRecord.model_validate({
        "requested_topology": requested, "T_palm_objectfile": T.tolist(), "joints": {"j": x},
        "recognition": {"label": tied[0], "score": 1.0, "tied": tied},
        "simulation": {"strict": {"success": held, "reason": "held" if held else "moved"}}})


def stats(label, fc, final, network_s) -> Stats:
    s = Stats(label_checks=label[1], label_passed=label[0], fc_checks=fc[1], fc_passed=fc[0],
              final_checks=final[1], final_passed=final[0])
    s.timings_s["network"] = network_s
    return s


@pytest.fixture
def cells():
    return [
        # o1/M3: 4 attempts, 3 found; held: g1 (M3) and g2 (tie M3/M12); g3 (M3) failed.
        Cell("h", "o1", "M3", 4, (grasp("M3", ["M3"], True, 0.0), grasp("M3", ["M3", "M12"], True, 0.1),
                                  grasp("M3", ["M3"], False, 0.2)), stats((10, 20), (2, 5), (3, 4), 4.0), 0.95),
        # o2/M3: nothing found.
        Cell("h", "o2", "M3", 4, (), stats((0, 20), (0, 0), (0, 0), 2.0), 0.3),
        # o1/M12: 2 attempts, 1 found and held but recognised as M3.
        Cell("h", "o1", "M12", 2, (grasp("M12", ["M3"], True, 0.3),), None, 0.95),
        # o2/M12: 2 attempts, both held as M12.
        Cell("h", "o2", "M12", 2, (grasp("M12", ["M12"], True, 0.4), grasp("M12", ["M12"], True, 0.5)), None, 0.3),
    ]


def test_tie_policy_splits_credit():
    assert topology_credit(grasp("M3", ["M3"], True)) == 1.0
    assert topology_credit(grasp("M3", ["M3", "M12"], True)) == 0.5
    assert topology_credit(grasp("M3", ["M12", "M4", "M3"], True)) == pytest.approx(1 / 3)
    assert topology_credit(grasp("M3", ["M12"], True)) == 0.0


def test_success_rates(cells):
    assert sr_all_attempts(cells, "strict") == pytest.approx((2 + 0 + 1 + 2) / (4 + 4 + 2 + 2))
    # M3: only o1 is compatible (SR 2/4); M12: o1 1/2 and o2 2/2.
    assert sr_per_topology(cells, "strict") == pytest.approx({"M3": 0.5, "M12": 0.75})
    assert sr_per_topology_avg(cells, "strict") == pytest.approx(0.625)
    assert coverage(cells, "strict") == pytest.approx(3 / 4)
    assert sr_all_attempts(cells, "cotograsp") == 0.0  # never simulated under it: nothing held


def test_topology_compliance(cells):
    # M3: held credit 1 + 0.5 over 8 attempts; M12: 0 + 2 over 4 attempts.
    assert tc_per_topology(cells, "strict") == pytest.approx({"M3": 1.5 / 8, "M12": 0.5})
    assert tc(cells, "strict") == pytest.approx((1.5 / 8 + 0.5) / 2)
    # Before physics, of the 6 found grasps: 1 + 0.5 + 1 + 0 + 1 + 1.
    assert tc_before_physics(cells, "found") == pytest.approx(4.5 / 6)
    assert tc_before_physics(cells, "requested") == pytest.approx(4.5 / 12)


def test_entropy_confusion_and_stages(cells):
    f = np.array([0.5, 0.75]) / 1.25
    assert normalised_entropy(sr_per_topology(cells, "strict"), 2) == pytest.approx(-(f * np.log(f)).sum() / math.log(2))
    assert normalised_entropy({"M3": 1.0, "M12": 0.0}, 2) == 0.0
    assert confusion(cells) == {"M3": {"M3": 2.5, "M12": 0.5}, "M12": {"M3": 1.0, "M12": 2.0}}
    rates = pass_rates(cells)
    assert rates.pop("closing_check") is None  # no cell ran it
    assert rates == pytest.approx({"label_check": 10 / 40, "force_closure": 2 / 5, "final_check": 3 / 4})
    cells[0].stats.closing_checks, cells[0].stats.closing_passed = 4, 3
    assert pass_rates(cells)["closing_check"] == pytest.approx(3 / 4)
    assert found_rate(cells) == pytest.approx(6 / 12)
    assert stage_seconds_per_grasp(cells)["network"] == pytest.approx((4.0 + 2.0) / 6)


def test_diversity_is_the_mean_per_axis_std(cells):
    grasps = [g for c in cells for g in c.grasps]
    x = np.array([0.0, 0.1, 0.2, 0.3, 0.4, 0.5])
    d = diversity(grasps)
    assert d["t_std_m"] == pytest.approx(x.std() / 3)  # only x varies: mean over 3 axes
    assert d["R_std_rad"] == pytest.approx(0.0) and d["Q_std_rad"] == pytest.approx(x.std())
    assert diversity(grasps[:1]) == {"t_std_m": None, "R_std_rad": None, "Q_std_rad": None}


def test_summary_uses_the_same_definitions(cells):
    s = summarise(cells, ["strict"], {"M3": "precision", "M12": "precision"},
                  {"h": {"cells_failed": 1, "objects_failed": ["o3"]}})["h"]
    m = s["strict"]
    assert m["SR_all_attempts"] == pytest.approx(5 / 12) and m["SR_per_topology_avg"] == pytest.approx(0.625)
    assert m["TC"] == pytest.approx((1.5 / 8 + 0.5) / 2) and m["SR_per_group"] == pytest.approx({"precision": 0.625})
    assert m["SR_convex"] == pytest.approx((0.5 + 0.5) / 2) and m["SR_nonconvex"] == pytest.approx((0.0 + 1.0) / 2)
    assert s["grasps_found"] == 6 and s["attempts"] == 12 and s["cells"] == 5 and s["objects_failed"] == ["o3"]
    assert s["pre_physics_tc_of_found"] == pytest.approx(0.75)
