"""The ablation table of docs/results.md from `coto bench` folders (Allegro).

    .venv/bin/python benchmarks/ablation_table.py [--dev runs/dev25] [--ablations runs/ablation_]

The `none` row restricts the dev run to the ablation runs' objects and topologies (same
pipeline, 4 grasps per cell instead of 2), so the default is not simulated twice.
"""

from __future__ import annotations

import argparse
import glob
import json

from cotograsp_sdk.benchmark.report import summarise

ABLATIONS = ("no-label-check", "no-force-closure", "no-network")


def load(folder: str) -> list[dict]:
    return [json.load(open(f)) for f in sorted(glob.glob(f"{folder}/cells/allegro/*/*.json"))]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--dev", default="runs/dev25")
    ap.add_argument("--ablations", default="runs/ablation_", help="prefix; the ablation name is appended")
    args = ap.parse_args()
    runs = {ab: load(args.ablations + ab) for ab in ABLATIONS}
    cells = next(c for c in runs.values() if c)
    objects, topologies = {c["spec"]["object_name"] for c in cells}, {c["spec"]["topology"] for c in cells}
    none = [c for c in load(args.dev) if c["spec"]["object_name"] in objects and c["spec"]["topology"] in topologies]
    rows = [("none (default; from the dev run, 4 grasps per cell)", none)] + list(runs.items())
    print("| pipeline | cells | found / requested | label-check pass | force-closure pass | final-check pass | "
          "SR % cotograsp (per-topology avg / all attempts) | SR % strict (all attempts) | s per found grasp |")
    print("|---|---|---|---|---|---|---|---|---|")
    for name, cs in rows:
        if not cs:
            continue
        s = summarise(cs, ["cotograsp", "strict"])["allegro"]
        c, st = s["cotograsp"], s["strict"]
        print(f"| {name} | {len(cs)} | {s['grasps_found']} / {s['attempts']} | {s['label_check_pass_rate']:.2f} | "
              f"{s['force_closure_pass_rate']:.3f} | {s['final_check_pass_rate']:.2f} | {100 * c['SR_per_topology_avg']:.1f} / "
              f"{100 * c['SR_all_attempts']:.1f} | {100 * st['SR_all_attempts']:.1f} | {s['seconds_per_grasp']:.2f} |")


if __name__ == "__main__":
    main()
