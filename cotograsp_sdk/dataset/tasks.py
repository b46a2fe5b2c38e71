"""Dataset work units: one (object, topology) task -> N grasps, simulated and classified.

A worker builds its synthesiser (network, workspaces, simulator) once and reuses it for
every task it runs. Task output is one JSON file, written atomically."""

from __future__ import annotations

import hashlib
import signal
import time
from dataclasses import asdict, dataclass
from pathlib import Path

from cotograsp_sdk.errors import CotoError
from cotograsp_sdk.io import atomic_write_json


@dataclass(frozen=True)
class Task:
    hand: str
    object_name: str
    object_path: str
    scale: float | None
    target_size_m: float | None
    topology: str
    per: int
    seed: int
    sim: str | None  # protocol name or None

    @property
    def key(self) -> str:
        return f"{self.object_name}/{self.topology}"

    def relpath(self) -> str:
        return f"tasks/{self.object_name}/{self.topology}.json"


def sha256_of(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


class TaskRunner:
    """Per-worker state: the hand, its network and simulator are loaded once."""

    def __init__(self, hand_name: str, weights: str | None = None):
        from cotograsp_sdk.hand import load_hand
        from cotograsp_sdk.physics.simulate import HandSimulator
        from cotograsp_sdk.synthesis.pipeline import GraspSynthesizer

        self.hand = load_hand(hand_name)
        self.synth = GraspSynthesizer(self.hand, weights)
        self.sim = HandSimulator(self.hand)
        self.tasks_run = 0

    def run(self, task: Task, out: str, timeout_s: float | None = None) -> dict:
        """Run one task and write its file; returns {"file", "sha256", "grasps", "held", "wall_s"}."""
        from cotograsp_sdk.objects.geometry import ObjectGeometry
        from cotograsp_sdk.objects.loading import load_object
        from cotograsp_sdk.physics.protocol import protocol
        from cotograsp_sdk.physics.simulate import simulate_record

        t0 = time.perf_counter()
        if timeout_s:
            signal.signal(signal.SIGALRM, _timeout)
            signal.alarm(int(max(1, timeout_s)))
        try:
            obj = load_object(task.object_path, scale=task.scale, target_size_m=task.target_size_m)
            geo = ObjectGeometry(obj)
            try:
                res = self.synth.run(obj, task.topology, num=task.per, seed=task.seed)
                grasps, note = res["grasps"], None
            except CotoError as err:  # e.g. no grasp found: a valid, empty result
                grasps, note = [], str(err)
            for g in grasps:
                if task.sim:
                    g["simulation"] = {task.sim: simulate_record(self.sim, obj, geo, g, protocol(task.sim))}
        finally:
            if timeout_s:
                signal.alarm(0)
        path = Path(out) / task.relpath()
        atomic_write_json(path, {"task": asdict(task), "object": {"path": str(obj.path), "scale": obj.scale},
                                 "note": note, "grasps": grasps})
        self.tasks_run += 1
        held = sum(bool(g.get("simulation", {}).get(task.sim or "", {}).get("success")) for g in grasps)
        return {"file": task.relpath(), "sha256": sha256_of(path), "grasps": len(grasps), "held": held,
                "wall_s": time.perf_counter() - t0}


def _timeout(signum, frame):
    raise TimeoutError("task timed out")
