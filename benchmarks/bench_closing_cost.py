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
    from cotograsp_sdk.objects.geometry import ObjectGeometry
    from cotograsp_sdk.objects.sets import object_set
    from cotograsp_sdk.synthesis.options import SynthesisOptions
    from cotograsp_sdk.synthesis.pipeline import GraspSynthesizer, NoGraspFound

    torch.set_num_threads(1)
    hand = load_hand(hand_name)
    synths = {"closing check": GraspSynthesizer(hand, options=SynthesisOptions(closing_check=True)),
              "no closing check": GraspSynthesizer(hand, options=SynthesisOptions(closing_check=False))}
    totals = {k: {"requested": 0, "found": 0, "wall_s": 0.0, "stages_s": {}, "closing_checks": 0, "closing_passed": 0}
              for k in synths}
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
                    found, stats = len(res.grasps), res.stats
                except NoGraspFound as err:
                    found, stats = 0, err.stats
                tot = totals[setting]
                tot["requested"] += 1
                tot["found"] += found
                tot["wall_s"] += time.perf_counter() - t
                tot["closing_checks"] += stats.closing_checks
                tot["closing_passed"] += stats.closing_passed
                for stage, s in stats.timings_s.items():
                    tot["stages_s"][stage] = tot["stages_s"].get(stage, 0.0) + s
                print(hand_name, name, topology, setting, found, round(time.perf_counter() - t, 2), flush=True)
    out = {}
    for setting, tot in totals.items():
        n = max(tot["found"], 1)
        out[setting] = {"requested": tot["requested"], "found": tot["found"],
                        "s_per_found_grasp": round(tot["wall_s"] / n, 3),
                        "stage_s_per_found_grasp": {k: round(v / n, 3) for k, v in tot["stages_s"].items()},
                        "closing_checks": tot["closing_checks"], "closing_passed": tot["closing_passed"]}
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
