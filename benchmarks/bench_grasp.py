"""Grasp-synthesis benchmark over dev objects, per hand and topology (pre-physics).

    .venv/bin/python benchmarks/bench_grasp.py --from-bench runs/dev25 [--out benchmarks/results/grasp.json]
    .venv/bin/python benchmarks/bench_grasp.py --scaling-only [--out ...]

Per topology, from the cells of a `coto bench` run (same synthesis, nothing recomputed):
label-consistency pass rate (network samples), force-closure pass rate, final-check pass
rate, grasps found / requested, pre-physics topology compliance (the recogniser on the
optimised grasp, ties split: metrics/credit.py) of found and of requested grasps, mean penetration figures,
and seconds per found grasp with the stage breakdown. The time of searches that found
nothing counts (divided by the grasps found), as a user waiting for them would see it.
Then how time scales with --num on one object (measured here, one process, all cores).
Writes JSON and a Markdown table next to it.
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

#: Object and topology for the --num scaling measurement: a pair that finds grasps reliably
#: (Allegro on the toy cylinder with M12 in the dev bench), so the figure is about speed.
SCALING_CASE = ("allegro", "toy_cylinder", "M12")
SCALING_NUMS = (1, 4, 16)


def rows_from_bench(folder: Path) -> dict:
    """Per (hand, topology): the metrics module's definitions over that subset of cells."""
    from cotograsp_sdk.engine.execute import OBJECT_FAILED
    from cotograsp_sdk.engine.manifest import read_results
    from cotograsp_sdk.metrics.cells import cell_from_result, group_by
    from cotograsp_sdk.metrics.compliance import tc_before_physics
    from cotograsp_sdk.metrics.stage_rates import pass_rates, stage_seconds_per_grasp

    cells = [cell_from_result(r, str(folder)) for r in read_results(folder) if r["status"] != OBJECT_FAILED]
    rows = {}
    for (hand, topo), cs in sorted(group_by(cells, lambda c: (c.hand, c.topology)).items(),
                                   key=lambda kv: (kv[0][0], int(kv[0][1][1:]))):
        grasps = [g for c in cs for g in c.grasps]
        rates = pass_rates(cs)
        stages = {k: round(v, 4) for k, v in stage_seconds_per_grasp(cs).items()}
        rows[f"{hand}/{topo}"] = {
            "hand": hand, "topology": topo, "cells": len(cs), "found": len(grasps), "requested": sum(c.requested for c in cs),
            "label_consistency_rate": rates["label_check"], "force_closure_rate": rates["force_closure"],
            "final_check_rate": rates["final_check"],
            "tc_pre_physics_of_found": round(tc_before_physics(cs, "found"), 4),
            "tc_pre_physics_of_requested": round(tc_before_physics(cs, "requested"), 4),
            "mean_max_penetration_mm": _mean([g.max_penetration_mm for g in grasps]),
            "mean_engine_penetration_mm": _mean([g.engine_penetration_mm for g in grasps if g.engine_penetration_mm is not None]),
            "seconds_per_found_grasp": round(sum(stages.values()), 3) if grasps else None,
            "seconds_searched": round(sum(sum(c.stats.timings_s.values()) for c in cs if c.stats), 2),
            "stage_seconds_per_found_grasp": stages,
        }
    return rows


def _mean(v: list) -> float | None:
    return round(float(np.mean(v)), 2) if v else None


def scaling() -> list[dict]:
    from cotograsp_sdk.hand import load_hand
    from cotograsp_sdk.objects.sets import object_set
    from cotograsp_sdk.synthesis.pipeline import GraspSynthesizer

    hand_name, obj_name, topo = SCALING_CASE
    obj = next(e for e in object_set("dev") if e.name == obj_name).load()
    synth = GraspSynthesizer(load_hand(hand_name))
    synth.run(obj, topo, num=1, seed=99)  # warm-up: caches, sub-workspace, PyBullet scene
    out = []
    for num in SCALING_NUMS:
        t = time.perf_counter()
        res = synth.run(obj, topo, num=num, seed=0)
        total = time.perf_counter() - t - res.preprocess_s
        out.append({"case": "/".join(SCALING_CASE), "num": num, "found": len(res.grasps), "seconds": round(total, 3),
                    "seconds_per_grasp": round(total / max(1, len(res.grasps)), 3)})
        print(out[-1])
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--from-bench", help="a `coto bench` output folder")
    ap.add_argument("--scaling-only", action="store_true")
    ap.add_argument("--out", default="benchmarks/results/grasp.json")
    args = ap.parse_args()
    from cotograsp_sdk.io import atomic_write_json, atomic_write_text

    out = Path(args.out)
    report = json.loads(out.read_text()) if out.is_file() else {}
    if args.from_bench:
        bench = json.loads((Path(args.from_bench) / "results.json").read_text())
        report["rows"] = rows_from_bench(Path(args.from_bench))
        report["source"] = {"bench": args.from_bench, "objects_spec": bench.get("objects_spec"), "per": bench.get("per"),
                            "commit": bench.get("commit"), "workers": "2 processes, 1 torch thread each"}
    if args.scaling_only or args.from_bench:
        report["scaling"] = scaling()
    report["machine"] = {"cpu_count": os.cpu_count(), "platform": platform.platform()}
    report["commit"] = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
    atomic_write_json(out, report)
    rate = lambda v: "-" if v is None else f"{v:.3f}"  # noqa: E731
    lines = ["| hand | topology | found/req | label-check pass | force-closure pass | final-check pass | TC pre-physics of found / of requested | pen. mm mesh / engine | s per found grasp |",
             "|---|---|---|---|---|---|---|---|---|"]
    for row in report.get("rows", {}).values():
        spg = "-" if row["seconds_per_found_grasp"] is None else f"{row['seconds_per_found_grasp']:.2f}"
        lines.append(f"| {row['hand']} | {row['topology']} | {row['found']}/{row['requested']} | {rate(row['label_consistency_rate'])} | "
                     f"{rate(row['force_closure_rate'])} | {rate(row['final_check_rate'])} | {row['tc_pre_physics_of_found']:.2f} / "
                     f"{row['tc_pre_physics_of_requested']:.2f} | {row['mean_max_penetration_mm']} / {row['mean_engine_penetration_mm']} | {spg} |")
    lines += ["", "Scaling with --num (" + "/".join(SCALING_CASE) + "): " + ", ".join(
        f"{s['num']}: {s['seconds']:.2f} s ({s['found']} found)" for s in report.get("scaling", []))]
    atomic_write_text(out.with_suffix(".md"), "\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
