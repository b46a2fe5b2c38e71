"""Every metric of one benchmark run, per hand, as the JSON results.json and report.md carry."""

from __future__ import annotations

from cotograsp_sdk.metrics.cells import Cell, group_by
from cotograsp_sdk.metrics.compliance import tc, tc_before_physics, tc_per_topology
from cotograsp_sdk.metrics.confusion import confusion
from cotograsp_sdk.metrics.coverage import coverage
from cotograsp_sdk.metrics.diversity import diversity
from cotograsp_sdk.metrics.entropy import normalised_entropy
from cotograsp_sdk.metrics.funnel import funnel
from cotograsp_sdk.metrics.stage_rates import pass_rates, stage_seconds_per_grasp
from cotograsp_sdk.metrics.success_rate import (sr_all_attempts, sr_by_convexity, sr_per_object, sr_per_topology,
                                                sr_per_topology_avg)


def protocol_metrics(cells: list[Cell], protocol: str, groups: dict[str, str]) -> dict:
    sr_t, tc_t = sr_per_topology(cells, protocol), tc_per_topology(cells, protocol)
    M = len(sr_t)
    per_group: dict[str, list[float]] = {}
    for t, v in sr_t.items():
        per_group.setdefault(groups.get(t, "?"), []).append(v)
    return {
        "SR_per_topology_avg": sr_per_topology_avg(cells, protocol),
        "SR_all_attempts": sr_all_attempts(cells, protocol),
        "TC": tc(cells, protocol),
        "H_SR": normalised_entropy(sr_t, M), "H_TC": normalised_entropy(tc_t, M),
        "coverage_after_filter": coverage(cells, protocol),
        "SR_per_topology": sr_t, "TC_per_topology": tc_t,
        "SR_per_group": {g: sum(v) / len(v) for g, v in per_group.items()},
        "SR_per_object": sr_per_object(cells, protocol),
        "funnel": funnel(cells, protocol)["all"] if cells else {},
        "funnel_per_group": funnel(cells, protocol, lambda c: groups.get(c.topology, "?")),
        "funnel_per_topology": funnel(cells, protocol, lambda c: c.topology),
        **sr_by_convexity(cells, protocol),
    }


def summarise(cells: list[Cell], protocols: list[str], groups: dict[str, str], failures: dict | None = None) -> dict:
    """hand -> metrics. `groups`: topology id -> group (power, precision, ...); `failures`:
    hand -> {"cells_failed": n, "objects_failed": [names]} from the run engine."""
    out = {}
    for hand, hc in sorted(group_by(cells, lambda c: c.hand).items()):
        hc = sorted(hc, key=lambda c: (c.object, int(c.topology[1:])))
        grasps = [g for c in hc for g in c.grasps]
        rates = pass_rates(hc)
        stage = stage_seconds_per_grasp(hc)
        fail = (failures or {}).get(hand, {})
        out[hand] = {
            "cells": len(hc) + fail.get("cells_failed", 0), "cells_failed": fail.get("cells_failed", 0),
            "objects_failed": fail.get("objects_failed", []),
            "objects": len({c.object for c in hc}), "topologies": len({c.topology for c in hc}),
            "label_check_pass_rate": rates["label_check"], "force_closure_pass_rate": rates["force_closure"],
            "final_check_pass_rate": rates["final_check"], "closing_check_pass_rate": rates["closing_check"],
            "grasps_found": len(grasps), "attempts": sum(c.requested for c in hc),
            "seconds_per_grasp": sum(stage.values()), "stage_seconds_per_grasp": stage,
            "pre_physics_tc_of_found": tc_before_physics(hc, "found"),
            "max_penetration_mm_mean": sum(g.max_penetration_mm for g in grasps) / len(grasps) if grasps else None,
            **{p: protocol_metrics(hc, p, groups) for p in protocols},
            "confusion": confusion(hc),
            "diversity": diversity(grasps),
        }
    return out
