"""The physics check's closing, ablated on the same grasps: every grasp of a `coto bench` run
simulated again under each protocol with each closing (physics/protocol.py CLOSINGS;
docs/physics.md), so only the closing differs.

    .venv/bin/python benchmarks/bench_closing.py runs/it_cells [--protocols strict,cotograsp] \
        [--closings balanced,least-push] [--cells 100 --seed 0] \
        [--out benchmarks/results/closing.json] [--workers 2]

--cells draws that many of the run's cells (unit files) at random, every grasp of each.

Writes, per protocol and closing: grasps held / simulated and the failure classes
(physics/outcome.py), and the run's folder, so the numbers can be traced.
"""

from __future__ import annotations

import argparse
import json
import os
from collections import Counter
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from cotograsp_sdk.parallel import SPAWN


def _simulate_unit(args) -> list[dict]:
    """Every grasp of one bench unit file under each protocol name: [{protocol: outcome}]."""
    path, protocols = args
    from cotograsp_sdk.hand import load_hand
    from cotograsp_sdk.objects.geometry import ObjectGeometry
    from cotograsp_sdk.objects.loading import load_object
    from cotograsp_sdk.objects.sets import local_path
    from cotograsp_sdk.physics.outcome import physics_outcome
    from cotograsp_sdk.physics.protocol import protocol
    from cotograsp_sdk.physics.simulate import HandSimulator, simulate_record
    from cotograsp_sdk.record import parse_records

    data = json.loads(Path(path).read_text())
    u = data["unit"]
    hand = load_hand(u["hand"])
    obj = load_object(local_path(u["object_path"]), scale=u["scale"], target_size_m=u["target_size_m"])
    geo, sim = ObjectGeometry(obj), HandSimulator(hand)
    out = []
    for g in parse_records(data.get("grasps", []), path):
        row = {}
        for name in protocols:
            proto = protocol(name)
            row[name] = physics_outcome(simulate_record(sim, obj, geo, g, proto), proto)
        out.append(row)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("run", help="a coto bench output folder (its units/ are read)")
    ap.add_argument("--protocols", default="strict,cotograsp")
    ap.add_argument("--closings", default="balanced,least-push", help="comma list of physics/protocol.py CLOSINGS")
    ap.add_argument("--cells", type=int, help="a random sample of this many cells (default: all)")
    ap.add_argument("--seed", type=int, default=0, help="of the --cells sample")
    ap.add_argument("--out", default="benchmarks/results/closing.json")
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    args = ap.parse_args()
    presets = [p.strip() for p in args.protocols.split(",") if p.strip()]
    names = [f"{p}:{c.strip()}" for p in presets for c in args.closings.split(",") if c.strip()]
    files = sorted(str(f) for f in Path(args.run, "units").glob("*/*/*.json"))
    if args.cells is not None and args.cells < len(files):
        import random

        files = sorted(random.Random(args.seed).sample(files, args.cells))
    with ProcessPoolExecutor(args.workers, mp_context=SPAWN) as pool:
        rows = [r for unit in pool.map(_simulate_unit, [(f, names) for f in files]) for r in unit]
    # The run by folder name: its path is this machine's.
    result = {"run": Path(args.run).name, "cells": len(files), "seed": args.seed if args.cells else None,
              "grasps": len(rows), "protocols": {}}
    for name in names:
        outcomes = Counter(r[name] for r in rows)
        result["protocols"][name] = {"held": outcomes.get("held", 0), "simulated": len(rows),
                                     "outcomes": dict(outcomes.most_common())}
        print(f"{name:22s} held {outcomes.get('held', 0)}/{len(rows)}  {dict(outcomes.most_common())}")
    from cotograsp_sdk.io import atomic_write_text

    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(Path(args.out), json.dumps(result, indent=1) + "\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
