"""Two `coto bench` runs on the cells both ran: SR over all attempts per hand and topology group,
B's SR as a multiple of A's, each run's failure funnel and seconds per found grasp by stage (the universal network against the per-hand ones, a fine-tuned
checkpoint against the shipped one). `coto bench --compare` sets whole runs side by side; this
one holds the cells equal, so a 10-object run can be set against the first 10 objects of a
25-object run (the same seed per object, so the same cells).

    .venv/bin/python benchmarks/compare_cells.py runs/dev25 runs/universal10 [--protocol strict] \
        [--out benchmarks/results/network/universal_vs_hand.json]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from cotograsp_sdk.engine.execute import OBJECT_FAILED
from cotograsp_sdk.metrics.cells import Cell, cell_from_result, group_by
from cotograsp_sdk.metrics.funnel import funnel
from cotograsp_sdk.metrics.success_rate import sr_all_attempts
from cotograsp_sdk.topology.templates import default_templates


def cells_of(run: Path) -> dict[tuple[str, str, str], Cell]:
    """(hand, object, topology) -> the run's cell (objects that failed to load left out)."""
    out = {}
    for f in sorted(run.glob("units/*/*/*.json")):
        result = json.loads(f.read_text())
        if result.get("status") != OBJECT_FAILED:
            c = cell_from_result(result, str(f))
            out[(c.hand, c.object, c.topology)] = c
    return out


def seconds_per_found(cells: list[Cell]) -> dict[str, float]:
    """Synthesis stage -> seconds per found grasp over `cells` (failed searches counted)."""
    found = sum(len(c.grasps) for c in cells)
    total: dict[str, float] = {}
    for c in cells:
        for stage, s in (c.stats.timings_s if c.stats else {}).items():
            total[stage] = total.get(stage, 0.0) + s
    return {stage: round(s / found, 3) for stage, s in total.items()} if found else {}


def compare(a: dict, b: dict, protocol: str) -> dict:
    """Per hand: per group ("all" first) attempts, found and SR of each run, and B's SR / A's;
    each run's failure funnel under `protocol` and seconds per found grasp by stage."""
    groups = {t.id: t.group for t in default_templates()}
    common = sorted(set(a) & set(b))
    report: dict = {}
    for hand, keys in group_by(common, lambda k: k[0]).items():
        rows = {"all": keys, **group_by(keys, lambda k: groups.get(k[2], "other"))}
        report[hand] = {}
        for name, ks in rows.items():
            ca, cb = [a[k] for k in ks], [b[k] for k in ks]
            sa, sb = sr_all_attempts(ca, protocol), sr_all_attempts(cb, protocol)
            report[hand][name] = {"cells": len(ks), "attempts": sum(c.requested for c in ca),
                                  "found_a": sum(len(c.grasps) for c in ca), "found_b": sum(len(c.grasps) for c in cb),
                                  "sr_a": round(sa, 4), "sr_b": round(sb, 4),
                                  "ratio": round(sb / sa, 3) if sa > 0 else None}
        for run, cells in (("a", a), ("b", b)):
            report[hand][f"funnel_{run}"] = funnel([cells[k] for k in keys], protocol)["all"]
            report[hand][f"seconds_per_found_{run}"] = seconds_per_found([cells[k] for k in keys])
    return report


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("a", help="the reference run (a coto bench --out folder)")
    ap.add_argument("b", help="the run compared with it")
    ap.add_argument("--protocol", default="strict")
    ap.add_argument("--out", help="write the comparison here (JSON)")
    args = ap.parse_args()
    report = compare(cells_of(Path(args.a)), cells_of(Path(args.b)), args.protocol)
    if not report:
        raise SystemExit(f"{args.a} and {args.b} have no cell in common")
    for hand, rows in report.items():
        for name, r in rows.items():
            if name.startswith(("funnel_", "seconds_per_found_")):
                continue
            ratio = "-" if r["ratio"] is None else f"{r['ratio']:.2f}x"
            print(f"{hand:10s} {name:16s} {r['cells']:4d} cells  found {r['found_a']:4d} / {r['found_b']:4d}  "
                  f"SR ({args.protocol}) {100 * r['sr_a']:5.1f} % / {100 * r['sr_b']:5.1f} %  {ratio}")
        print(f"{hand}: failure funnel ({args.protocol}), attempts A / B")
        fa, fb = rows["funnel_a"], rows["funnel_b"]
        for outcome in sorted(set(fa) | set(fb), key=lambda o: -(fa.get(o, 0) + fb.get(o, 0))):
            print(f"  {outcome:44s} {fa.get(outcome, 0):5d} / {fb.get(outcome, 0):5d}")
        sa, sb = rows["seconds_per_found_a"], rows["seconds_per_found_b"]
        print(f"{hand}: seconds per found grasp by stage, A / B: "
              + ", ".join(f"{st} {sa.get(st, 0):.3f} / {sb.get(st, 0):.3f}" for st in dict.fromkeys([*sa, *sb]))
              + f"; total {sum(sa.values()):.3f} / {sum(sb.values()):.3f}")
    if args.out:
        from cotograsp_sdk.io import atomic_write_json

        # The runs by folder name: their paths are this machine's.
        atomic_write_json(args.out, {"a": Path(args.a).name, "b": Path(args.b).name, "protocol": args.protocol,
                                     "hands": report})
        print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
