"""Grasp-synthesis benchmark over dev objects, per hand and topology (pre-physics).

    .venv/bin/python benchmarks/bench_grasp.py [--hands allegro,shadow] [--objects 10] [--per 2]
        [--out benchmarks/results/grasp.json]

Per topology: label-consistency pass rate (network samples), force-closure pass rate,
grasps found / requested, pre-physics topology compliance (the recogniser on the
optimised grasp, ties split), mean max penetration, time per grasp with the stage
breakdown. Also: how time per grasp scales with --num on one object. Writes JSON and a
Markdown table next to it; resumable (finished hand x topology rows are kept).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import time
from pathlib import Path

import numpy as np


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--hands", default="allegro,shadow")
    ap.add_argument("--objects", type=int, default=10)
    ap.add_argument("--per", type=int, default=2)
    ap.add_argument("--out", default="benchmarks/results/grasp.json")
    args = ap.parse_args()
    from cotograsp_sdk.errors import CotoError
    from cotograsp_sdk.hand import load_hand
    from cotograsp_sdk.io import atomic_write_json, atomic_write_text
    from cotograsp_sdk.objects.sets import object_set
    from cotograsp_sdk.synthesis.pipeline import GraspSynthesizer

    out = Path(args.out)
    report = json.loads(out.read_text()) if out.is_file() else {"rows": {}}
    refs = object_set("dev")[: args.objects]
    objects = [r.load() for r in refs]
    for name in args.hands.split(","):
        hand = load_hand(name)
        synth = GraspSynthesizer(hand)
        for topo in synth.predictor.topologies.ids():
            key = f"{name}/{topo}"
            if key in report["rows"]:
                continue
            agg = {"requested": 0, "found": 0, "label_checks": 0, "label_passed": 0, "fc_checks": 0, "fc_passed": 0,
                   "tc_credit": 0.0, "penetration_mm": [], "timings_s": {}, "grasp_seconds": 0.0, "errors": 0}
            for i, obj in enumerate(objects):
                agg["requested"] += args.per
                t = time.perf_counter()
                try:
                    res = synth.run(obj, topo, num=args.per, seed=i)
                except CotoError:
                    agg["errors"] += 1
                    continue
                s = res["stats"]
                agg["grasp_seconds"] += time.perf_counter() - t - res["preprocess_s"]
                agg["found"] += len(res["grasps"])
                for k in ("label_checks", "label_passed"):
                    agg[k] += getattr(s, k)
                agg["fc_checks"] += s.fc_checks
                agg["fc_passed"] += s.fc_passed
                for k, v in s.timings_s.items():
                    agg["timings_s"][k] = agg["timings_s"].get(k, 0.0) + v
                for g in res["grasps"]:
                    rec = g["recognition"]
                    agg["tc_credit"] += (1.0 / len(rec["tied"])) if topo in rec["tied"] else 0.0
                    agg["penetration_mm"].append(g["max_penetration_mm"])
            n = max(1, agg["found"])
            row = {
                "hand": name, "topology": topo, "objects": len(objects), "per": args.per,
                "found": agg["found"], "requested": agg["requested"],
                "label_consistency_rate": round(agg["label_passed"] / max(1, agg["label_checks"]), 4),
                "force_closure_rate": round(agg["fc_passed"] / max(1, agg["fc_checks"]), 4),
                "tc_pre_physics_of_found": round(agg["tc_credit"] / n, 4),
                "tc_pre_physics_of_requested": round(agg["tc_credit"] / max(1, agg["requested"]), 4),
                "mean_max_penetration_mm": round(float(np.mean(agg["penetration_mm"])), 2) if agg["penetration_mm"] else None,
                "seconds_per_found_grasp": round(agg["grasp_seconds"] / n, 3),
                "stage_seconds_per_found_grasp": {k: round(v / n, 4) for k, v in agg["timings_s"].items()},
            }
            report["rows"][key] = row
            print(json.dumps(row))
            atomic_write_json(out, report)
    # Scaling with --num on the first object and the first hand's M3.
    if "scaling" not in report:
        hand = load_hand(args.hands.split(",")[0])
        synth = GraspSynthesizer(hand)
        scaling = []
        for num in (1, 4, 16):
            t = time.perf_counter()
            res = synth.run(objects[0], "M3", num=num, seed=0)
            total = time.perf_counter() - t - res["preprocess_s"]
            scaling.append({"num": num, "found": len(res["grasps"]), "seconds": round(total, 3),
                            "seconds_per_grasp": round(total / max(1, len(res["grasps"])), 3)})
            print(scaling[-1])
        report["scaling"] = scaling
    report["machine"] = {"cpu_count": os.cpu_count(), "platform": platform.platform()}
    report["commit"] = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
    report["objects"] = [r.name for r in refs]
    atomic_write_json(out, report)
    lines = ["| hand | topology | found/req | label-check pass | force-closure pass | TC pre-physics (of found) | max pen. mm | s/grasp |",
             "|---|---|---|---|---|---|---|---|"]
    for row in report["rows"].values():
        lines.append(f"| {row['hand']} | {row['topology']} | {row['found']}/{row['requested']} | {row['label_consistency_rate']:.2f} | "
                     f"{row['force_closure_rate']:.2f} | {row['tc_pre_physics_of_found']:.2f} | {row['mean_max_penetration_mm']} | "
                     f"{row['seconds_per_found_grasp']:.2f} |")
    atomic_write_text(out.with_suffix(".md"), "\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
