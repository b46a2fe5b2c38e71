"""Simulate the grasps of a grasp file, in parallel: one PyBullet client per worker process."""

from __future__ import annotations

import os
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from cotograsp_sdk.physics.protocol import protocol
from cotograsp_sdk.parallel import SPAWN
from cotograsp_sdk.record import GraspFile, GraspRecord, SimulationRecord

_WORKER: dict = {}


def object_path(grasp_file: GraspFile, base: Path) -> Path:
    """The file's object: portable (`pybullet_data:...`), absolute, or relative to the grasp
    file's folder `base`."""
    from cotograsp_sdk.objects.sets import local_path

    p = local_path(grasp_file.object.path)
    return p if p.is_absolute() else base / p


def _init(hand_name: str, obj_path: str, scale: float | None, parent: int | None = None) -> None:
    from cotograsp_sdk.engine.lifecycle import die_with_parent
    from cotograsp_sdk.hand import load_hand
    from cotograsp_sdk.objects.geometry import ObjectGeometry
    from cotograsp_sdk.objects.loading import load_object
    from cotograsp_sdk.physics.simulate import HandSimulator

    if parent is not None:  # a pool worker: a killed `coto simulate` must not leave it running
        die_with_parent(parent)
    hand = load_hand(hand_name)
    obj = load_object(obj_path, total_scale=scale)
    _WORKER.update(hand=hand, obj=obj, geo=ObjectGeometry(obj), sim=HandSimulator(hand))


def _simulate_one(args) -> SimulationRecord:
    from cotograsp_sdk.physics.simulate import simulate_record

    grasp, proto_name = args
    return simulate_record(_WORKER["sim"], _WORKER["obj"], _WORKER["geo"], grasp, protocol(proto_name))


def simulate_grasps(grasp_file: GraspFile, base: Path, proto_name: str, workers: int | None = None) -> list[SimulationRecord]:
    protocol(proto_name)  # fail early on a bad name
    workers = max(1, min(workers or os.cpu_count() or 1, len(grasp_file.grasps)))
    init = (grasp_file.hand, str(object_path(grasp_file, base)), grasp_file.object.scale)
    jobs: list[tuple[GraspRecord, str]] = [(g, proto_name) for g in grasp_file.grasps]
    if workers == 1:
        _init(*init)
        return [_simulate_one(j) for j in jobs]
    with ProcessPoolExecutor(workers, mp_context=SPAWN, initializer=_init, initargs=(*init, os.getpid())) as pool:
        return list(pool.map(_simulate_one, jobs))
