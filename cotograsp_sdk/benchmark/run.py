"""`coto bench`: hands x objects x topologies x N grasps -> simulate -> classify -> metrics.

A planner and a reporter on top of the run engine (engine/): every cell is one work unit,
run with timeouts, retries and checksum-verified resume; the metrics come from metrics/."""

from __future__ import annotations

import os
import platform
import subprocess
from pathlib import Path

from cotograsp_sdk import __version__
from cotograsp_sdk.benchmark.gallery import gallery_pictures, write_gallery
from cotograsp_sdk.benchmark.report import write_report
from cotograsp_sdk.engine.execute import OBJECT_FAILED
from cotograsp_sdk.engine.manifest import read_results
from cotograsp_sdk.engine.runner import DEFAULT_RETRIES, DEFAULT_UNIT_TIMEOUT_S, run_units
from cotograsp_sdk.engine.unit import WorkUnit
from cotograsp_sdk.errors import CotoError
from cotograsp_sdk.io import atomic_write_json
from cotograsp_sdk.metrics.cells import cell_from_result
from cotograsp_sdk.metrics.summary import summarise
from cotograsp_sdk.objects.sets import portable_path, resolve_objects
from cotograsp_sdk.plugins.registry import get_registry
from cotograsp_sdk.synthesis.options import ABLATIONS
from cotograsp_sdk.topology.templates import default_templates, topologies_of

RESULTS_SCHEMA = "cotograsp-bench-results/2"


def plan(hands: list[str], objects: str, limit: int | None, topologies: str, per: int, protocols: tuple[str, ...],
         ablation: str, seed: int, weights: str | None = None) -> list[WorkUnit]:
    if ablation not in ABLATIONS:
        raise CotoError(f"unknown ablation {ablation!r}; valid: {', '.join(ABLATIONS)}")
    if per < 1:
        raise CotoError(f"--per must be at least 1, got {per}")
    refs = resolve_objects(objects, limit)
    if not refs:
        raise CotoError(f"objects {objects!r}: no objects found")
    units = []
    reg = get_registry()
    for hand in hands:
        ht = topologies_of(reg.get(hand))
        ids = ht.ids() if topologies == "all" else [ht.get(t).id for t in topologies.split(",")]
        for i, ref in enumerate(refs):
            for t in ids:
                units.append(WorkUnit(hand, ref.name, portable_path(ref.path), ref.scale, ref.target_size_m, t, per, seed + i,
                                      protocols, ablation, weights))
    return units


def run(hands: list[str], objects: str, limit: int | None, topologies: str, per: int, protocols: tuple[str, ...],
        out: Path, resume: bool, ablation: str = "none", seed: int = 0, workers: int | None = None,
        progress: bool = True, retries: int = DEFAULT_RETRIES, timeout_s: float = DEFAULT_UNIT_TIMEOUT_S,
        weights: str | None = None, device: str = "cpu") -> dict:
    """weights: the network checkpoint of every cell (a path, or "universal"; None: each hand's own).
    device: where the cells' synthesis runs (SynthesisOptions.device; PyBullet stays on the CPU)."""
    units = plan(hands, objects, limit, topologies, per, protocols, ablation, seed, weights)
    params = {"hands": hands, "objects": objects, "limit": limit, "topologies": topologies, "per": per,
              "protocols": list(protocols), "ablation": ablation, "seed": seed}
    if weights is not None:  # only then: runs made before --weights existed still resume
        params["weights"] = weights
    run_summary = run_units(units, out, "bench", params, workers=workers, retries=retries, timeout_s=timeout_s,
                            resume=resume, progress=progress, describe="bench", device=device)
    results = read_results(out, units)
    cells = [cell_from_result(r, f"{out}/{r['unit']['hand']}/{r['unit']['object_name']}/{r['unit']['topology']}")
             for r in results if r["status"] != OBJECT_FAILED]
    failures: dict = {}
    for r in results:
        if r["status"] == OBJECT_FAILED:
            f = failures.setdefault(r["unit"]["hand"], {"cells_failed": 0, "objects_failed": []})
            if r["unit"]["object_name"] not in f["objects_failed"]:
                f["objects_failed"].append(r["unit"]["object_name"])
    for u in units:
        if run_summary.manifest.entry(u)["status"] == "failed":
            failures.setdefault(u.hand, {"cells_failed": 0, "objects_failed": []})["cells_failed"] += 1
    groups = {t.id: t.group for t in default_templates()}
    summary = summarise(cells, list(protocols), groups, failures)
    meta = {
        "sdk_version": __version__, "objects_spec": objects, "limit": limit, "topologies": topologies, "per": per,
        "protocols": list(protocols), "ablation": ablation, "weights": weights, "seed": seed, "cells": len(units),
        "cells_run_now": run_summary.ran_now, "cells_failed": run_summary.failed,
        "wall_s_now": round(run_summary.wall_s, 1), "workers": workers or os.cpu_count(), "device_now": device,
        "commit": subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True,
                                 cwd=Path(__file__).parent).stdout.strip() or "unknown",
        "machine": f"{platform.platform()}, {os.cpu_count()} cores",
    }
    unit_of = {(r["unit"]["hand"], r["unit"]["object_name"], r["unit"]["topology"]): r["unit"] for r in results}
    write_gallery(gallery_pictures(out, cells, unit_of, protocols[0]), workers)
    results_json = {"schema": RESULTS_SCHEMA, **meta, "summary": summary}
    atomic_write_json(out / "results.json", results_json)
    write_report(out, summary, meta, list(protocols), cells)
    return results_json
