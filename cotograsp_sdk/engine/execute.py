"""Running one work unit in a worker: hands, synthesisers and simulators are built once per
worker and reused; the object's geometry is built once per unit and shared by synthesis and
simulation. The unit's result file is written atomically."""

from __future__ import annotations

import hashlib
import signal
import time
import traceback
from pathlib import Path

from cotograsp_sdk.engine.unit import WorkUnit
from cotograsp_sdk.errors import CotoError
from cotograsp_sdk.io import atomic_write_json

#: Result-file statuses: the unit ran (grasps may be 0), or its object could not be loaded
#: (deterministic: not retried). Exceptions are not results: the runner retries them.
DONE, OBJECT_FAILED = "done", "object_failed"
RESULT_FORMAT = "cotograsp-unit/1"


def sha256_of(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


class UnitTimeout(Exception):
    pass


def _timeout(signum, frame):
    raise UnitTimeout("unit timed out")


class UnitExecutor:
    """Per-worker state. `run` executes units of any hand, ablation and protocol mix.
    device: where every synthesiser's network and optimiser run (SynthesisOptions.device); a
    setting of the worker, not of the unit, so a run resumes on another device."""

    def __init__(self, device: str = "cpu"):
        self.device = device
        self._hands: dict = {}
        self._synths: dict = {}
        self._sims: dict = {}
        self.units_run = 0

    def hand(self, name: str):
        from cotograsp_sdk.hand import load_hand

        if name not in self._hands:
            self._hands[name] = load_hand(name)
        return self._hands[name]

    def synthesizer(self, unit: WorkUnit):
        from cotograsp_sdk.synthesis.options import ablation_options
        from cotograsp_sdk.synthesis.pipeline import GraspSynthesizer

        key = (unit.hand, unit.ablation, unit.weights)
        if key not in self._synths:
            options = ablation_options(unit.ablation).model_copy(update={"device": self.device})
            self._synths[key] = GraspSynthesizer(self.hand(unit.hand), unit.weights, options)
        return self._synths[key]

    def simulator(self, hand_name: str):
        from cotograsp_sdk.physics.simulate import HandSimulator

        if hand_name not in self._sims:
            self._sims[hand_name] = HandSimulator(self.hand(hand_name))
        return self._sims[hand_name]

    def run(self, unit: WorkUnit, out: str, timeout_s: float | None = None) -> dict:
        """Run `unit`, write DIR/units/<key>.json; returns the manifest entry's fields."""
        t0 = time.perf_counter()
        if timeout_s:
            signal.signal(signal.SIGALRM, _timeout)
            signal.alarm(int(max(1, timeout_s)))
        try:
            result = self._compute(unit)
        finally:
            if timeout_s:
                signal.alarm(0)
        result["wall_s"] = round(time.perf_counter() - t0, 3)
        path = Path(out) / unit.relpath
        atomic_write_json(path, result)
        self.units_run += 1
        return manifest_fields(unit, result, path)

    def _compute(self, unit: WorkUnit) -> dict:
        from cotograsp_sdk.objects.geometry import ObjectGeometry
        from cotograsp_sdk.objects.loading import load_object
        from cotograsp_sdk.objects.sets import local_path, portable_path
        from cotograsp_sdk.physics.protocol import protocol
        from cotograsp_sdk.physics.simulate import simulate_record
        from cotograsp_sdk.synthesis.pipeline import NoGraspFound

        record = {"format": RESULT_FORMAT, "unit": unit.to_dict(), "status": DONE, "object": None,
                  "synthesis": {"found": 0}, "grasps": []}
        try:
            obj = load_object(local_path(unit.object_path), scale=unit.scale, target_size_m=unit.target_size_m)
        except CotoError as err:
            record.update(status=OBJECT_FAILED, error=str(err))
            return record
        synth = self.synthesizer(unit)
        geo = ObjectGeometry(obj)  # once per unit: synthesis and simulation share it
        record["object"] = {"path": portable_path(obj.path), "scale": obj.scale, "extents_m": [float(e) for e in obj.extents],
                            "convexity": geo.convexity}
        try:
            res = synth.run(obj, unit.topology, num=unit.per, seed=unit.seed, geometry=geo)
            grasps, stats, error = res.grasps, res.stats, None
        except NoGraspFound as err:  # the work spent counts: its stats go into the pass rates and timings
            grasps, stats, error = [], err.stats, str(err)
        except CotoError as err:  # e.g. an object too large for this hand: a valid, empty result
            grasps, stats, error = [], None, str(err)
        record["synthesis"] = {"found": len(grasps), "error": error, "stats": stats.to_dict() if stats else None,
                               "device": synth.options.device}
        if unit.protocols:
            sim = self.simulator(unit.hand)
            for g in grasps:
                for p in unit.protocols:
                    g.simulation[p] = simulate_record(sim, obj, geo, g, protocol(p))
        record["grasps"] = [g.model_dump(mode="json") for g in grasps]
        return record


def manifest_fields(unit: WorkUnit, result: dict, path: Path) -> dict:
    """A finished unit's manifest entry, from its result and the file it was written to."""
    grasps = result["grasps"]
    held = {p: sum(bool(g.get("simulation", {}).get(p, {}).get("success")) for g in grasps) for p in unit.protocols}
    return {"status": result["status"], "sha256": sha256_of(path), "grasps": len(grasps), "held": held,
            "wall_s": result.get("wall_s", 0.0)}


def describe_exception(err: BaseException) -> str:
    return f"{err!r}\n{traceback.format_exc(limit=3)}"
