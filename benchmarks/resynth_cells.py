"""Re-synthesise a bench run's cells with the current code, nothing simulated: the stage seconds
per found grasp, and whether each cell's grasps are the ones the run recorded.

    .venv/bin/python benchmarks/resynth_cells.py RUN_FOLDER [--after 2026-12-24T11:00] [--shard 0/2] [--out x.json]

Two uses: timing cells again on a quiet machine (a run's seconds are wall clock, so cells that
shared the CPU with other work read slow), and checking that a change meant to leave grasps
alone does (same joints in every cell). `--after`: only cells whose unit file was written at or
after that local time; `--shard k/n`: every n-th of them from the k-th, so n processes (one
thread each, as the bench's workers) split the work. Prints and writes found, the recorded
found, the cells with the same joints, and the stage seconds.
"""

from __future__ import annotations

import argparse
import collections
import datetime
import json
import os
from pathlib import Path


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("run", type=Path, help="a `coto bench --out` folder")
    ap.add_argument("--after", help="ISO local time: only cells finished at or after it")
    ap.add_argument("--shard", default="0/1", help="k/n: every n-th cell from the k-th (default: 0/1, all)")
    ap.add_argument("--out", type=Path, help="JSON of the figures (default: print only)")
    args = ap.parse_args()
    k, n = (int(x) for x in args.shard.split("/"))
    cut = datetime.datetime.fromisoformat(args.after).timestamp() if args.after else float("-inf")

    import torch

    from cotograsp_sdk.hand import load_hand
    from cotograsp_sdk.io import atomic_write_json
    from cotograsp_sdk.objects.geometry import ObjectGeometry
    from cotograsp_sdk.objects.loading import load_object
    from cotograsp_sdk.objects.sets import local_path
    from cotograsp_sdk.synthesis.pipeline import GraspSynthesizer, NoGraspFound

    torch.set_num_threads(1)  # as a bench worker on its share of the cores
    files = sorted(f for f in args.run.glob("units/*/*/*.json") if os.path.getmtime(f) >= cut)[k::n]
    synths: dict[str, GraspSynthesizer] = {}
    seconds: collections.Counter = collections.Counter()
    found = recorded = same = requested = 0
    for f in files:
        cell = json.loads(f.read_text())
        u = cell["unit"]
        if u["ablation"] != "none" or u["weights"]:
            raise SystemExit(f"{f}: ablation {u['ablation']!r}, weights {u['weights']!r}: this script re-runs the defaults only")
        requested += u["per"]
        if u["hand"] not in synths:
            synths[u["hand"]] = GraspSynthesizer(load_hand(u["hand"]))
        obj = load_object(local_path(u["object_path"]), scale=u["scale"], target_size_m=u["target_size_m"])
        try:
            res = synths[u["hand"]].run(obj, u["topology"], num=u["per"], seed=u["seed"], geometry=ObjectGeometry(obj))
            grasps, stats = res.grasps, res.stats
        except NoGraspFound as err:
            grasps, stats = [], err.stats
        seconds.update(stats.timings_s)
        found += len(grasps)
        recorded += (cell.get("synthesis") or {}).get("found", 0)
        same += [g.joints for g in grasps] == [g["joints"] for g in cell["grasps"]]
    report = {"run": str(args.run), "cells": len(files), "requested": requested, "found": found,
              "recorded_found": recorded, "cells_with_the_recorded_joints": same,
              "s_per_found_grasp": round(sum(seconds.values()) / max(found, 1), 4),
              "stage_s_per_found_grasp": {s: round(v / max(found, 1), 4) for s, v in seconds.items()},
              "stage_s": {s: round(v, 3) for s, v in seconds.items()}}
    print(report)
    if args.out:
        atomic_write_json(args.out, report)


if __name__ == "__main__":
    main()
