"""Two `coto bench` runs on the cells both ran: SR over all attempts per hand and topology group,
B's SR as a multiple of A's (the universal network against the per-hand ones, a fine-tuned
checkpoint against the shipped one), and each run's failure funnel and seconds per found grasp
by stage. `coto bench --compare` sets whole runs side by side; this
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
from cotograsp_sdk.metrics.stage_rates import stage_seconds_per_grasp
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


def compare(a: dict, b: dict, protocol: str) -> dict:
    """Per hand, per group ("all" first): attempts, found and SR of each run, and B's SR / A's."""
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
    return report


def funnels_and_seconds(a: dict, b: dict, protocol: str) -> dict:
    """Per hand, on the common cells: each run's failure funnel under `protocol` (attempts per
    outcome) and seconds per found grasp by synthesis stage."""
    common = sorted(set(a) & set(b))
    return {hand: {run: {"funnel": funnel([cells[k] for k in keys], protocol)["all"],
                         "seconds_per_found": {st: round(v, 3) for st, v in
                                               stage_seconds_per_grasp([cells[k] for k in keys]).items()}}
                   for run, cells in (("a", a), ("b", b))}
            for hand, keys in group_by(common, lambda k: k[0]).items()}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("a", help="the reference run (a coto bench --out folder)")
    ap.add_argument("b", help="the run compared with it")
    ap.add_argument("--protocol", default="strict")
    ap.add_argument("--out", help="write the comparison here (JSON)")
    args = ap.parse_args()
    a, b = cells_of(Path(args.a)), cells_of(Path(args.b))
    report, figures = compare(a, b, args.protocol), funnels_and_seconds(a, b, args.protocol)
    if not report:
        raise SystemExit(f"{args.a} and {args.b} have no cell in common")
    for hand, rows in report.items():
        for name, r in rows.items():
            ratio = "-" if r["ratio"] is None else f"{r['ratio']:.2f}x"
            print(f"{hand:10s} {name:16s} {r['cells']:4d} cells  found {r['found_a']:4d} / {r['found_b']:4d}  "
                  f"SR ({args.protocol}) {100 * r['sr_a']:5.1f} % / {100 * r['sr_b']:5.1f} %  {ratio}")
        fa, fb = figures[hand]["a"]["funnel"], figures[hand]["b"]["funnel"]
        print(f"{hand}: failure funnel ({args.protocol}), attempts A / B")
        for outcome in sorted(set(fa) | set(fb), key=lambda o: -(fa.get(o, 0) + fb.get(o, 0))):
            print(f"  {outcome:44s} {fa.get(outcome, 0):5d} / {fb.get(outcome, 0):5d}")
        sa, sb = figures[hand]["a"]["seconds_per_found"], figures[hand]["b"]["seconds_per_found"]
        print(f"{hand}: seconds per found grasp by stage, A / B: "
              + ", ".join(f"{st} {sa[st]:.3f} / {sb[st]:.3f}" for st in sa)
              + f"; total {sum(sa.values()):.3f} / {sum(sb.values()):.3f}")
    if args.out:
        from cotograsp_sdk.io import atomic_write_json

        # The runs by folder name: their paths are this machine's.
        atomic_write_json(args.out, {"a": Path(args.a).name, "b": Path(args.b).name, "protocol": args.protocol,
                                     "hands": report, "funnels_and_seconds": figures})
        print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
