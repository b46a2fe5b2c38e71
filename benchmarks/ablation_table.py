"""The ablation table of docs/results.md from `coto bench` folders, as JSON and Markdown.

    .venv/bin/python benchmarks/ablation_table.py --dev runs/dev25 --ablations runs/ablation_ \
        [--hand allegro] [--out benchmarks/results/ablations/table.json]

Every row, the default pipeline's too, is computed by the metrics module from unit files
that the JSON names: the `none` row restricts the dev run to the ablation runs' objects and
topologies (same pipeline, its own grasps per cell), so the default is not simulated twice.
"""

from __future__ import annotations

import argparse
import os
import subprocess
from pathlib import Path

from cotograsp_sdk.engine.execute import OBJECT_FAILED
from cotograsp_sdk.engine.manifest import read_results
from cotograsp_sdk.io import atomic_write_json, atomic_write_text
from cotograsp_sdk.metrics.cells import cell_from_result
from cotograsp_sdk.metrics.summary import summarise
from cotograsp_sdk.synthesis.options import ABLATIONS
from cotograsp_sdk.topology.templates import default_templates

PROTOCOLS = ["strict", "cotograsp"]


def cells_of(folder: Path, hand: str) -> list:
    return [cell_from_result(r, str(folder)) for r in read_results(folder)
            if r["status"] != OBJECT_FAILED and r["unit"]["hand"] == hand]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--dev", default="runs/dev25")
    ap.add_argument("--ablations", default="runs/ablation_", help="prefix; the ablation name is appended")
    ap.add_argument("--hand", default="allegro")
    ap.add_argument("--out", default="benchmarks/results/ablations/table.json")
    args = ap.parse_args()
    names = [a for a in ABLATIONS if a != "none"]
    runs = {a: cells_of(Path(args.ablations + a), args.hand) for a in names if (Path(args.ablations + a) / "manifest.json").is_file()}
    some = next(c for c in runs.values() if c)
    objects, topologies = {c.object for c in some}, {c.topology for c in some}
    none = [c for c in cells_of(Path(args.dev), args.hand) if c.object in objects and c.topology in topologies]
    groups = {t.id: t.group for t in default_templates()}
    rows = []
    for name, cs, source in [("none", none, args.dev)] + [(a, runs[a], args.ablations + a) for a in runs]:
        s = summarise(cs, PROTOCOLS, groups)[args.hand]
        rows.append({"ablation": name, "source": os.path.relpath(source), "cells": len(cs),
                     "found": s["grasps_found"], "requested": s["attempts"],
                     "label_check_pass_rate": s["label_check_pass_rate"], "force_closure_pass_rate": s["force_closure_pass_rate"],
                     "final_check_pass_rate": s["final_check_pass_rate"], "seconds_per_grasp": s["seconds_per_grasp"],
                     **{f"{p}_{k}": s[p][k] for p in PROTOCOLS for k in ("SR_all_attempts", "SR_per_topology_avg", "TC")}})
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
    out = Path(args.out)
    atomic_write_json(out, {"hand": args.hand, "objects": sorted(objects), "topologies": sorted(topologies),
                            "commit": commit, "rows": rows})
    rate = lambda v, d=2: "-" if v is None else f"{v:.{d}f}"  # noqa: E731
    lines = ["| pipeline | cells | found / requested | label-check pass | force-closure pass | final-check pass | "
             "SR % strict (all attempts) | SR % cotograsp (all attempts / per-topology avg) | s per found grasp |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['ablation']} | {r['cells']} | {r['found']} / {r['requested']} | {rate(r['label_check_pass_rate'])} | "
                     f"{rate(r['force_closure_pass_rate'], 3)} | {rate(r['final_check_pass_rate'])} | "
                     f"{100 * r['strict_SR_all_attempts']:.1f} | {100 * r['cotograsp_SR_all_attempts']:.1f} / "
                     f"{100 * r['cotograsp_SR_per_topology_avg']:.1f} | {r['seconds_per_grasp']:.2f} |")
    atomic_write_text(out.with_suffix(".md"), "\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
