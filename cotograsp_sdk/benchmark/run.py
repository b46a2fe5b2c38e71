"""`coto bench`: hands x objects x topologies x N grasps -> simulate -> classify -> metrics.

Resumable: every finished cell is a file; a rerun with --resume skips those. Cells run in
a process pool (one PyBullet client and one network per worker)."""

from __future__ import annotations

import os
import platform
import subprocess
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

import numpy as np
from tqdm import tqdm

from cotograsp_sdk import __version__
from cotograsp_sdk.benchmark.cells import CellSpec, load_cells, run_cell
from cotograsp_sdk.benchmark.report import summarise, write_report
from cotograsp_sdk.errors import CotoError
from cotograsp_sdk.io import atomic_write_json
from cotograsp_sdk.objects.sets import resolve_objects
from cotograsp_sdk.plugins.registry import get_registry
from cotograsp_sdk.topology.templates import HandTopologies
from cotograsp_sdk.parallel import SPAWN

ABLATIONS = ("none", "no-label-check", "no-force-closure", "no-network")
GALLERY_PER_OUTCOME = 3


def plan(hands: list[str], objects: str, limit: int | None, topologies: str, per: int, protocols: tuple[str, ...],
         ablation: str, seed: int) -> list[CellSpec]:
    if ablation not in ABLATIONS:
        raise CotoError(f"unknown ablation {ablation!r}; valid: {', '.join(ABLATIONS)}")
    refs = resolve_objects(objects, limit)
    if not refs:
        raise CotoError(f"objects {objects!r}: no objects found")
    cells = []
    reg = get_registry()
    for hand in hands:
        ht = HandTopologies(reg.get(hand).spec.zone_ids(), hand)
        ids = ht.ids() if topologies == "all" else [ht.get(t).id for t in topologies.split(",")]
        for i, ref in enumerate(refs):
            for t in ids:
                cells.append(CellSpec(hand, ref.name, str(ref.path), ref.scale, ref.target_size_m, t, per, protocols,
                                      ablation, seed + i))
    return cells


def _limit_threads(threads: int) -> None:
    import torch

    torch.set_num_threads(threads)  # one core's share per worker: no oversubscription


def _run_in_worker(spec: CellSpec, out: str) -> dict:
    rec = run_cell(spec, Path(out))
    return {"status": rec["status"], "found": len(rec["grasps"]), "wall_s": rec.get("wall_s", 0.0)}


def run(hands: list[str], objects: str, limit: int | None, topologies: str, per: int, protocols: tuple[str, ...],
        out: Path, resume: bool, ablation: str = "none", seed: int = 0, workers: int | None = None,
        progress: bool = True) -> dict:
    cells = plan(hands, objects, limit, topologies, per, protocols, ablation, seed)
    existing = [c for c in cells if c.path(out).is_file()]
    if existing and not resume:
        raise CotoError(f"{out} already holds {len(existing)} finished cells; add --resume to continue it, or choose a new --out")
    todo = [c for c in cells if not c.path(out).is_file()]
    workers = max(1, min(workers or os.cpu_count() or 1, len(todo) or 1))
    t0 = time.perf_counter()
    bar = tqdm(total=len(cells), initial=len(cells) - len(todo), desc="bench", unit="cell", disable=not progress)
    if workers == 1:
        for c in todo:
            _run_in_worker(c, str(out))
            bar.update()
    else:
        threads = max(1, (os.cpu_count() or 1) // workers)
        with ProcessPoolExecutor(workers, mp_context=SPAWN, initializer=_limit_threads, initargs=(threads,)) as pool:
            for f in as_completed([pool.submit(_run_in_worker, c, str(out)) for c in todo]):
                f.result()
                bar.update()
    bar.close()
    records = load_cells(out)
    wanted = {str(c.path(out)) for c in cells}
    records = [r for r in records if str(CellSpec(**{**r["spec"], "protocols": tuple(r["spec"]["protocols"])}).path(out)) in wanted]
    summary = summarise(records, list(protocols))
    meta = {
        "sdk_version": __version__, "objects_spec": objects, "limit": limit, "topologies": topologies, "per": per,
        "protocols": list(protocols), "ablation": ablation, "seed": seed, "cells": len(cells),
        "cells_run_now": len(todo), "wall_s_now": round(time.perf_counter() - t0, 1), "workers": workers,
        "commit": subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True,
                                 cwd=Path(__file__).parent).stdout.strip() or "unknown",
        "machine": f"{platform.platform()}, {os.cpu_count()} cores",
    }
    _gallery(out, records, protocols[0])
    results = {"schema": "cotograsp-bench-results/1", **meta, "summary": summary}
    atomic_write_json(out / "results.json", results)
    write_report(out, summary, meta, list(protocols), records)
    return results


def _gallery(out: Path, records: list[dict], proto: str) -> None:
    from cotograsp_sdk.hand import load_hand
    from cotograsp_sdk.objects.loading import load_object
    from cotograsp_sdk.viz import render_grasp
    import torch

    chosen = {"held": [], "failed": []}
    for r in records:
        for g in r["grasps"]:
            key = "held" if g.get("simulation", {}).get(proto, {}).get("success") else "failed"
            if len(chosen[key]) < GALLERY_PER_OUTCOME:
                chosen[key].append((r, g))
    hands = {}
    for key, items in chosen.items():
        for i, (r, g) in enumerate(items):
            path = out / "gallery" / f"{key}_{i}.png"
            if path.is_file():
                continue
            s = r["spec"]
            hand = hands.setdefault(s["hand"], load_hand(s["hand"]))
            obj = load_object(s["object_path"], scale=s["scale"], target_size_m=s["target_size_m"])
            q = torch.tensor([[g["joints"][j] for j in hand.spec.joints]], dtype=torch.float32)
            with torch.no_grad():
                H = hand.handprint.at(hand.model, q)[0, :, :3].numpy()
            pts, _ = obj.surface_samples(2000)
            T = np.asarray(g["T_palm_object"]) @ obj.T_original_centred
            render_grasp(path, f"{key} ({proto}): {s['hand']} {s['topology']} on {s['object_name']}, recognised "
                         f"{g['recognition']['label']}", H, hand.handprint.zone.numpy(), pts @ T[:3, :3].T + T[:3, 3])
