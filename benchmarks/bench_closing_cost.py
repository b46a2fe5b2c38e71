"""What the synthesis closing check costs: seconds per found grasp with and without it, on the
same fixed cells, in one process of one thread (as a bench worker), the two settings
interleaved cell by cell so that the VM's drifting speed falls on both alike.

    .venv/bin/python benchmarks/bench_closing_cost.py [--hands allegro,shadow] [--out benchmarks/results/closing_cost.json]

Cells: CELL_OBJECTS x CELL_TOPOLOGIES (precision, power and palm grasps), `--num 1`, seed 0; each
object's geometry is built before the clock starts. Writes, per hand and setting: found of
requested, seconds per found grasp (failed searches counted), the stage seconds per found
grasp, and the closing checks run / passed.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

#: Dev objects and topologies of the cells: the four objects and five topologies whose records
#: the speed issue's digests were taken on (docs/results.md), so the figures compare with those.
CELL_OBJECTS = ("mug", "duck", "random_001", "toy_prism")
CELL_TOPOLOGIES = ("M3", "M5", "M9", "M12", "M21")


def hand_rows(hand_name: str) -> dict:
    import torch

    from cotograsp_sdk.hand import load_hand
    from cotograsp_sdk.metrics.cells import Cell
    from cotograsp_sdk.metrics.stage_rates import stage_seconds_per_grasp
    from cotograsp_sdk.objects.geometry import ObjectGeometry
    from cotograsp_sdk.objects.sets import object_set
    from cotograsp_sdk.synthesis.options import SynthesisOptions
    from cotograsp_sdk.synthesis.pipeline import GraspSynthesizer, NoGraspFound

    torch.set_num_threads(1)
    hand = load_hand(hand_name)
    synths = {"closing check": GraspSynthesizer(hand, options=SynthesisOptions(closing_check=True)),
              "no closing check": GraspSynthesizer(hand, options=SynthesisOptions(closing_check=False))}
    cells: dict[str, list[Cell]] = {k: [] for k in synths}
    wall_s = dict.fromkeys(synths, 0.0)
    refs = {r.name: r for r in object_set("dev")}
    for name in CELL_OBJECTS:
        obj = refs[name].load()
        geo = ObjectGeometry(obj)
        geo.physics_depth_grid  # preprocessing before the clock
        for topology in CELL_TOPOLOGIES:
            if topology not in hand.topologies.ids():
                continue
            for setting, synth in synths.items():
                t = time.perf_counter()
                try:
                    res = synth.run(obj, topology, num=1, seed=0, geometry=geo)
                    grasps, stats = tuple(res.grasps), res.stats
                except NoGraspFound as err:
                    grasps, stats = (), err.stats
                wall_s[setting] += time.perf_counter() - t
                cells[setting].append(Cell(hand_name, name, topology, 1, grasps, stats))
                print(hand_name, name, topology, setting, len(grasps), round(time.perf_counter() - t, 2), flush=True)
    out = {}
    for setting, mine in cells.items():
        found = sum(len(c.grasps) for c in mine)
        out[setting] = {"requested": len(mine), "found": found,
                        "s_per_found_grasp": round(wall_s[setting] / max(found, 1), 3),
                        "stage_s_per_found_grasp": {k: round(v, 3) for k, v in stage_seconds_per_grasp(mine).items()},
                        "closing_checks": sum(c.stats.closing_checks for c in mine),
                        "closing_passed": sum(c.stats.closing_passed for c in mine)}
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--hands", default="allegro,shadow")
    ap.add_argument("--out", default="benchmarks/results/closing_cost.json")
    args = ap.parse_args()
    import platform

    from cotograsp_sdk.io import atomic_write_json

    result = {"cells": {"objects": list(CELL_OBJECTS), "topologies": list(CELL_TOPOLOGIES), "num": 1, "seed": 0},
              "machine": platform.processor() or platform.machine(), "threads": 1,
              "hands": {h: hand_rows(h) for h in args.hands.split(",")}}
    atomic_write_json(Path(args.out), result)
    print(json.dumps(result["hands"], indent=1))


if __name__ == "__main__":
    main()
