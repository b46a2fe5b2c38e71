"""What a synthesis option costs: seconds per found grasp under two or more bench ablations
(synthesis/options.py ABLATIONS) on the same cells, in one process of one thread (as a bench
worker), the settings interleaved cell by cell so that the VM's drifting speed (a third between
runs hours apart) falls on all alike. Nothing is simulated but what synthesis itself simulates.

    .venv/bin/python benchmarks/bench_option_cost.py [--ablations none,no-closing-check] \
        [--hands allegro,shadow | --run RUN_FOLDER [--shard k/n]] [--out benchmarks/results/option_cost.json]

Cells: by default CELL_OBJECTS x CELL_TOPOLOGIES (precision, power and palm grasps), `--num 1`,
seed 0; with `--run`, every cell of that `coto bench --out` folder (its hand, object, topology,
grasps per cell and seed), `--shard k/n` taking every n-th from the k-th so that n processes split
them (merge their files with `--merge A.json B.json ...`). Each object's geometry is built before
the clock starts. Writes, per hand and ablation: found of requested, seconds per found grasp
(failed searches counted), the stage seconds per found grasp, and the closing checks run / passed.
"""

from __future__ import annotations

import argparse
import json
import platform
import time
from pathlib import Path

#: Dev objects and topologies of the default cells: the four objects and five topologies whose
#: records the speed issue's digests were taken on (docs/results.md), so the figures compare.
CELL_OBJECTS = ("mug", "duck", "random_001", "toy_prism")
CELL_TOPOLOGIES = ("M3", "M5", "M9", "M12", "M21")


def fixed_cells(hands: list[str]) -> list[dict]:
    """The default cells, as bench unit dicts (hand, object_name, object_path, scale, target_size_m,
    topology, per, seed)."""
    from cotograsp_sdk.hand import load_hand
    from cotograsp_sdk.objects.sets import object_set, portable_path

    refs = {r.name: r for r in object_set("dev")}
    cells = []
    for hand in hands:
        ids = load_hand(hand).topologies.ids()
        for name in CELL_OBJECTS:
            ref = refs[name]
            cells += [{"hand": hand, "object_name": name, "object_path": portable_path(ref.path), "scale": ref.scale,
                       "target_size_m": ref.target_size_m, "topology": t, "per": 1, "seed": 0}
                      for t in CELL_TOPOLOGIES if t in ids]
    return cells


def run_cells(run: Path, shard: str) -> list[dict]:
    """The cells of a bench run folder (its unit records), every n-th from the k-th."""
    k, n = (int(x) for x in shard.split("/"))
    files = sorted(run.glob("units/*/*/*.json"))[k::n]
    return [json.loads(f.read_text())["unit"] for f in files]


def measure(cells: list[dict], ablations: list[str]) -> dict:
    """Per hand and ablation: the cells' figures (module docstring)."""
    import torch

    from cotograsp_sdk.hand import load_hand
    from cotograsp_sdk.metrics.cells import Cell
    from cotograsp_sdk.objects.geometry import ObjectGeometry
    from cotograsp_sdk.objects.loading import load_object
    from cotograsp_sdk.objects.sets import local_path
    from cotograsp_sdk.synthesis.options import ablation_options
    from cotograsp_sdk.synthesis.pipeline import GraspSynthesizer, NoGraspFound

    torch.set_num_threads(1)
    synths: dict[tuple[str, str], GraspSynthesizer] = {}
    done: dict[tuple[str, str], list] = {}
    wall_s: dict[tuple[str, str], float] = {}
    for u in cells:
        obj = load_object(local_path(u["object_path"]), scale=u["scale"], target_size_m=u["target_size_m"])
        geo = ObjectGeometry(obj)
        geo.physics_depth_grid  # preprocessing before the clock
        for ablation in ablations:
            key = (u["hand"], ablation)
            if key not in synths:
                synths[key] = GraspSynthesizer(load_hand(u["hand"]), options=ablation_options(ablation))
            t = time.perf_counter()
            try:
                res = synths[key].run(obj, u["topology"], num=u["per"], seed=u["seed"], geometry=geo)
                grasps, stats = tuple(res.grasps), res.stats
            except NoGraspFound as err:
                grasps, stats = (), err.stats
            wall_s[key] = wall_s.get(key, 0.0) + time.perf_counter() - t
            done.setdefault(key, []).append(Cell(u["hand"], u["object_name"], u["topology"], u["per"], grasps, stats))
            print(u["hand"], u["object_name"], u["topology"], ablation, len(grasps), round(time.perf_counter() - t, 2),
                  flush=True)
    return {f"{hand}/{ablation}": {"wall_s": round(wall_s[(hand, ablation)], 3), **figures(done[(hand, ablation)])}
            for hand, ablation in done}


def figures(cells) -> dict:
    from cotograsp_sdk.metrics.stage_rates import stage_seconds_per_grasp

    found = sum(len(c.grasps) for c in cells)
    stage_s = {k: v * max(found, 1) for k, v in stage_seconds_per_grasp(cells).items()}  # totals, to merge
    return {"requested": sum(c.requested for c in cells), "found": found, "stage_s": {k: round(v, 3) for k, v in stage_s.items()},
            "closing_checks": sum(c.stats.closing_checks for c in cells if c.stats),
            "closing_passed": sum(c.stats.closing_passed for c in cells if c.stats)}


def summarised(rows: dict) -> dict:
    """Rows with their per-found-grasp figures: wall and stage seconds over found."""
    out = {}
    for key, r in rows.items():
        per = max(r["found"], 1)
        out[key] = {**r, "s_per_found_grasp": round(r["wall_s"] / per, 3),
                    "stage_s_per_found_grasp": {k: round(v / per, 3) for k, v in r["stage_s"].items()}}
    return out


def merged(parts: list[dict]) -> dict:
    """Shard results summed: the same keys' counts and seconds added."""
    rows: dict[str, dict] = {}
    for part in parts:
        for key, r in part["rows"].items():
            if key not in rows:
                rows[key] = {k: (dict(v) if isinstance(v, dict) else v) for k, v in r.items()
                             if k not in ("s_per_found_grasp", "stage_s_per_found_grasp")}
                continue
            acc = rows[key]
            for k in ("wall_s", "requested", "found", "closing_checks", "closing_passed"):
                acc[k] = round(acc[k] + r[k], 3)
            for k, v in r["stage_s"].items():
                acc["stage_s"][k] = round(acc["stage_s"].get(k, 0.0) + v, 3)
    return summarised(rows)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--ablations", default="none,no-closing-check", help="comma-separated bench ablations")
    ap.add_argument("--hands", default="allegro,shadow", help="hands of the default cells")
    ap.add_argument("--run", type=Path, help="a `coto bench --out` folder: its cells instead of the default ones")
    ap.add_argument("--shard", default="0/1", help="with --run, k/n: every n-th cell from the k-th")
    ap.add_argument("--merge", nargs="+", type=Path, help="shard result files to merge into --out")
    ap.add_argument("--out", default="benchmarks/results/option_cost.json")
    args = ap.parse_args()
    from cotograsp_sdk.io import atomic_write_json

    if args.merge:
        parts = [json.loads(p.read_text()) for p in args.merge]
        # file names only: a result names no machine's paths (tests/test_packaging.py)
        result = {**parts[0], "shard": None, "rows": merged(parts), "merged_from": [p.name for p in args.merge]}
    else:
        cells = run_cells(args.run, args.shard) if args.run else fixed_cells(args.hands.split(","))
        result = {"cells": f"bench run {args.run.name}" if args.run else {"objects": list(CELL_OBJECTS),
                                                           "topologies": list(CELL_TOPOLOGIES), "num": 1, "seed": 0},
                  "shard": args.shard if args.run else None, "ablations": args.ablations.split(","),
                  "machine": platform.processor() or platform.machine(), "threads": 1,
                  "rows": summarised(measure(cells, args.ablations.split(",")))}
    atomic_write_json(Path(args.out), result)
    print(json.dumps(result["rows"], indent=1))


if __name__ == "__main__":
    main()
