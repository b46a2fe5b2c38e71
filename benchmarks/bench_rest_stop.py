"""Ending a push's hold once the object is at rest (Protocol.rest_window_s): how often the
outcome matches the full hold, and the simulated seconds it saves. Re-simulates stored grasps
of a `coto bench` run (one per unit, drawn at random) under each preset with the rest stop.
Then it compares each with the full-hold simulation the run recorded: outcome, reason, and
which way the flips go. A flip from failed to held is a failure the stop missed.

    .venv/bin/python benchmarks/bench_rest_stop.py runs/dev25x4_allegro_pb30 --hand allegro \
        [--grasps 100] [--window 0.2] [--shard 0/1] [--out benchmarks/results/rest_stop_allegro.json]

The seconds are those of one process; the run's recorded seconds were timed under other load,
so only the simulated hold (seconds of simulated time) is compared, not wall clock.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import random
import time
from pathlib import Path

PROTOCOLS = ("strict", "cotograsp")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("run", type=Path, help="a `coto bench --out` folder with simulated grasps")
    ap.add_argument("--hand", required=True)
    ap.add_argument("--grasps", type=int, default=100, help="grasps to re-simulate (one per unit)")
    ap.add_argument("--window", type=float, default=0.2, help="Protocol.rest_window_s (s)")
    ap.add_argument("--shard", default="0/1", help="k/n: every n-th unit from the k-th")
    ap.add_argument("--out", type=Path)
    args = ap.parse_args()

    from cotograsp_sdk.hand import load_hand
    from cotograsp_sdk.objects.geometry import ObjectGeometry
    from cotograsp_sdk.objects.loading import load_object
    from cotograsp_sdk.objects.sets import local_path
    from cotograsp_sdk.physics.protocol import protocol
    from cotograsp_sdk.physics.simulate import HandSimulator, simulate_record
    from cotograsp_sdk.record import parse_records

    k, n = map(int, args.shard.split("/"))
    files = sorted(args.run.glob(f"units/{args.hand}/*/*.json"))
    rng = random.Random(2)
    rng.shuffle(files)
    hand = load_hand(args.hand)
    sim = HandSimulator(hand)
    rows = []
    for f in files[k::n]:
        if len(rows) >= args.grasps * len(PROTOCOLS):
            break
        d = json.loads(f.read_text())
        if not d["grasps"]:
            continue
        u = d["unit"]
        obj = load_object(local_path(u["object_path"]), scale=u["scale"], target_size_m=u["target_size_m"])
        geo = ObjectGeometry(obj)
        i = rng.randrange(len(d["grasps"]))
        (g,) = parse_records(d["grasps"][i:i + 1], str(f))
        for name in PROTOCOLS:
            stored = g.simulation[name]
            t = time.perf_counter()
            r = simulate_record(sim, obj, geo, g, dataclasses.replace(protocol(name), rest_window_s=args.window))
            rows.append({"unit": str(f.relative_to(args.run)), "grasp": i, "protocol": name,
                         "success": r.success, "reason": r.reason, "full_success": stored.success,
                         "full_reason": stored.reason, "held_s": sum(r.held_s.values()),
                         "full_held_s": _full_hold_s(stored, protocol(name)), "wall_s": round(time.perf_counter() - t, 3)})
    summary = {}
    for name in PROTOCOLS:
        rs = [r for r in rows if r["protocol"] == name]
        summary[name] = {"grasps": len(rs), "same_outcome": sum(r["success"] == r["full_success"] for r in rs),
                         "same_reason": sum(r["reason"] == r["full_reason"] for r in rs),
                         "failed_now_held": sum(r["success"] and not r["full_success"] for r in rs),
                         "held_now_failed": sum(r["full_success"] and not r["success"] for r in rs),
                         "held_full": sum(r["full_success"] for r in rs), "held_now": sum(r["success"] for r in rs),
                         "simulated_hold_s": round(sum(r["held_s"] for r in rs), 2),
                         "simulated_hold_full_s": round(sum(r["full_held_s"] for r in rs), 2),
                         "wall_s": round(sum(r["wall_s"] for r in rs), 1)}
        s = summary[name]
        print(f"{args.hand} {name}: {s['grasps']} grasps, same outcome {s['same_outcome']}, same reason "
              f"{s['same_reason']}, failed -> held {s['failed_now_held']}, held -> failed {s['held_now_failed']}; "
              f"simulated hold {s['simulated_hold_full_s']} -> {s['simulated_hold_s']} s")
    if args.out:
        tmp = args.out.with_suffix(".tmp")
        tmp.write_text(json.dumps({"run": str(args.run), "hand": args.hand, "window_s": args.window,
                                   "shard": args.shard, "summary": summary, "rows": rows}, indent=1) + "\n")
        tmp.replace(args.out)


def _full_hold_s(sim, proto) -> float:
    """Simulated seconds of pushing in a full-hold record: hold_s per direction it simulated,
    the last (failing) one counted whole (an upper bound; such records do not store it)."""
    return proto.hold_s * len(sim.displacement_m)


if __name__ == "__main__":
    main()
