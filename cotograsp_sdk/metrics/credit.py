"""The tie policy: how much of a grasp counts as a topology."""

from __future__ import annotations

from cotograsp_sdk.record import GraspRecord


def topology_credit(grasp: GraspRecord, topology: str | None = None) -> float:
    """Share of `grasp` recognised as `topology` (default: the requested one): 1/k when its
    recognition ties k topologies including it, else 0. Unrecognised grasps give 0."""
    topology = topology or grasp.requested_topology
    rec = grasp.recognition
    if rec is None or topology not in rec.tied:
        return 0.0
    return 1.0 / len(rec.tied)
