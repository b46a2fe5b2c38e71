"""`coto bench` work units: one (hand, object, topology) cell = N grasps synthesised,
simulated under each protocol and classified. Each cell is written atomically to
DIR/cells/<hand>/<object>/<topology>.json, so a rerun skips finished cells."""

from __future__ import annotations

import json
import time
import traceback
from dataclasses import asdict, dataclass
from pathlib import Path

from cotograsp_sdk.errors import CotoError
from cotograsp_sdk.io import atomic_write_json

_STATE: dict = {}


@dataclass(frozen=True)
class CellSpec:
    hand: str
    object_name: str
    object_path: str
    scale: float | None
    target_size_m: float | None
    topology: str
    per: int
    protocols: tuple[str, ...]
    ablation: str  # "none", "no-label-check", "no-force-closure", "no-network"
    seed: int
    weights: str | None = None

    def path(self, out: Path) -> Path:
        return out / "cells" / self.hand / self.object_name / f"{self.topology}.json"


def _synth(spec: CellSpec):
    from cotograsp_sdk.hand import load_hand
    from cotograsp_sdk.synthesis.pipeline import GraspSynthesizer, Options

    key = (spec.hand, spec.ablation, spec.weights)
    if key not in _STATE:
        opts = Options(label_check=spec.ablation != "no-label-check", force_closure=spec.ablation != "no-force-closure",
                       use_network=spec.ablation != "no-network")
        _STATE[key] = GraspSynthesizer(load_hand(spec.hand), spec.weights, opts)
    return _STATE[key]


def _simulator(hand):
    from cotograsp_sdk.physics.simulate import HandSimulator

    if ("sim", hand.name) not in _STATE:
        _STATE[("sim", hand.name)] = HandSimulator(hand)
    return _STATE[("sim", hand.name)]


def run_cell(spec: CellSpec, out: Path) -> dict:
    """Synthesise, simulate and record one cell (run in a worker; models are cached per worker)."""
    from cotograsp_sdk.objects.geometry import ObjectGeometry
    from cotograsp_sdk.objects.loading import load_object
    from cotograsp_sdk.physics.protocol import protocol
    from cotograsp_sdk.physics.simulate import simulate_record
    from cotograsp_sdk.synthesis.pipeline import NoGraspFound

    record = {"spec": asdict(spec), "status": "done", "grasps": [], "error": None}
    t0 = time.perf_counter()
    try:
        obj = load_object(spec.object_path, scale=spec.scale, target_size_m=spec.target_size_m)
    except CotoError as err:
        record.update(status="object_failed", error=str(err))
        atomic_write_json(spec.path(out), record)
        return record
    try:
        synth = _synth(spec)
        geo = ObjectGeometry(obj)
        record["object"] = {"extents_m": [float(e) for e in obj.extents], "convexity": geo.convexity}
        try:
            res = synth.run(obj, spec.topology, num=spec.per, seed=spec.seed)
            grasps, stats, error = res["grasps"], res["stats"], None
        except NoGraspFound as err:  # the work spent counts: its stats go into the pass rates and timings
            grasps, stats, error = [], err.stats, str(err)
        except CotoError as err:
            grasps, stats, error = [], None, str(err)
        record["synthesis"] = {"found": len(grasps)}
        if stats is not None:
            record["synthesis"].update(
                poses=stats.poses, label_checks=stats.label_checks, label_passed=stats.label_passed,
                fc_checks=stats.fc_checks, fc_passed=stats.fc_passed, final_checks=stats.final_checks,
                final_passed=stats.final_passed, timings_s=stats.timings_s)
        if error:
            record["synthesis"]["error"] = error
        sim = _simulator(synth.hand)
        for g in grasps:
            g["simulation"] = {p: simulate_record(sim, obj, geo, g, protocol(p)) for p in spec.protocols}
            record["grasps"].append(g)
    except Exception as err:  # noqa: BLE001 - one broken cell must not stop the benchmark
        record.update(status="failed", error=f"{err!r}\n{traceback.format_exc(limit=3)}")
    record["wall_s"] = time.perf_counter() - t0
    atomic_write_json(spec.path(out), record)
    return record


def load_cells(out: Path) -> list[dict]:
    return [json.loads(p.read_text()) for p in sorted((out / "cells").glob("*/*/*.json"))]
