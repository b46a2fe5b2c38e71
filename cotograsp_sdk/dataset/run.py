"""`coto dataset`: grasp datasets at scale, planned as run-engine units (engine/) and run on
a local process pool or on Ray.

Layout of DIR (docs/dataset.md):
    manifest.json                         run parameters, versions, per-unit status
    units/<hand>/<object>/<topology>.json one result file per finished unit

Rerunning the same command resumes: a unit counts as done only when its file exists with
the checksum the manifest recorded.
"""

from __future__ import annotations

from pathlib import Path

from cotograsp_sdk.engine.runner import DEFAULT_RETRIES, DEFAULT_UNIT_TIMEOUT_S, RunSummary, run_units
from cotograsp_sdk.engine.unit import WorkUnit
from cotograsp_sdk.errors import CotoError
from cotograsp_sdk.objects.sets import portable_path, resolve_objects
from cotograsp_sdk.plugins.registry import get_registry
from cotograsp_sdk.topology.templates import topologies_of


def plan_units(hand: str, objects: str, topologies: str, per: int, protocol: str | None, seed: int,
               limit: int | None = None) -> list[WorkUnit]:
    if per < 1:
        raise CotoError(f"--per must be at least 1, got {per}")
    ht = topologies_of(get_registry().get(hand))
    ids = ht.ids() if topologies == "all" else [ht.get(t).id for t in topologies.split(",")]
    refs = resolve_objects(objects, limit)
    if not refs:
        raise CotoError(f"objects {objects!r}: no objects found")
    protocols = (protocol,) if protocol else ()
    return [WorkUnit(hand, r.name, portable_path(r.path), r.scale, r.target_size_m, t, per, seed + i * 100 + int(t[1:]), protocols)
            for i, r in enumerate(refs) for t in ids]


def run_dataset(hand: str, objects: str, topologies: str, per: int, out: Path, protocol: str | None = None,
                backend: str = "local", address: str | None = None, workers: int | None = None, seed: int = 0,
                limit: int | None = None, retries: int = DEFAULT_RETRIES, timeout_s: float = DEFAULT_UNIT_TIMEOUT_S,
                progress: bool = True, device: str = "cpu") -> dict:
    """device: where synthesis runs (SynthesisOptions.device); each unit file's `synthesis.device`
    and the manifest's `last_run.device` record it."""
    units = plan_units(hand, objects, topologies, per, protocol, seed, limit)
    params = {"hand": hand, "objects": objects, "limit": limit, "topologies": topologies, "per": per,
              "protocol": protocol, "seed": seed}
    s: RunSummary = run_units(units, out, "dataset", params, backend=backend, workers=workers, retries=retries,
                              timeout_s=timeout_s, resume=True, address=address, progress=progress,
                              describe=f"dataset {hand}", device=device)
    entries = [s.manifest.entry(u) for u in units]
    finished = [e for e in entries if e["status"] in ("done", "object_failed")]
    return {"tasks": s.units, "done": s.finished, "failed": s.failed,
            "grasps": sum(e.get("grasps", 0) for e in finished),
            "held": sum((e.get("held") or {}).get(protocol, 0) for e in finished) if protocol else 0,
            "ran_now": s.ran_now, "wall_s": s.wall_s, "grasps_now": s.grasps_now}
