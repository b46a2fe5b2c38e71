"""Simulate the grasps of a grasp file, in parallel: one PyBullet client per worker process."""

from __future__ import annotations

import os
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from cotograsp_sdk.physics.protocol import protocol
from cotograsp_sdk.parallel import SPAWN

_WORKER: dict = {}


def _init(hand_name: str, obj_path: str, scale: float | None) -> None:
    from cotograsp_sdk.hand import load_hand
    from cotograsp_sdk.objects.geometry import ObjectGeometry
    from cotograsp_sdk.objects.loading import load_object
    from cotograsp_sdk.physics.simulate import HandSimulator

    hand = load_hand(hand_name)
    obj = load_object(obj_path, scale=scale)
    _WORKER.update(hand=hand, obj=obj, geo=ObjectGeometry(obj), sim=HandSimulator(hand))


def _simulate_one(args) -> dict:
    from cotograsp_sdk.physics.simulate import simulate_record

    grasp, proto_name = args
    return simulate_record(_WORKER["sim"], _WORKER["obj"], _WORKER["geo"], grasp, protocol(proto_name))


def simulate_grasps(data: dict, base: Path, proto_name: str, workers: int | None = None) -> list[dict]:
    obj_path = Path(data["object"]["path"])
    if not obj_path.is_absolute():
        obj_path = base / obj_path
    protocol(proto_name)  # fail early on a bad name
    workers = max(1, min(workers or os.cpu_count() or 1, len(data["grasps"])))
    init = (data["hand"], str(obj_path), data["object"].get("scale"))
    jobs = [(g, proto_name) for g in data["grasps"]]
    if workers == 1:
        _init(*init)
        return [_simulate_one(j) for j in jobs]
    with ProcessPoolExecutor(workers, mp_context=SPAWN, initializer=_init, initargs=init) as pool:
        return list(pool.map(_simulate_one, jobs))
