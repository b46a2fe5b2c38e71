"""What the last-resort grasps of a `coto bench` run were worth: the grasps its closing check
lost (checks.closing_check False) but returned because the search ended with too few, split by
whether the strict simulation left the object untouched after the closing (physics/outcome.py
untouched_after_closing: the same closing as the check's), with how many held per protocol, and
the run's SR over all attempts and grasps found with and without the untouched ones.

Synthesis returns them last, after every grasp the closing kept and every lost one still
touched, so dropping them from a run's records gives exactly the run of code that never returns
them (as the pipeline does since the run at 4 grasps per cell of 2026-12-25).

    .venv/bin/python benchmarks/untouched_fallbacks.py runs/dev25x4_allegro_cc [...] [--out F.json]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from compare_cells import cells_of

from cotograsp_sdk.physics.outcome import untouched_after_closing

PROTOCOLS = ("strict", "cotograsp")


def summary(run: Path) -> dict:
    """Per hand: found, SR over all attempts per protocol with and without the untouched
    last-resort grasps, and the last-resort grasps' counts and holds."""
    out: dict = {}
    for (hand, _, _), cell in sorted(cells_of(run).items()):
        h = out.setdefault(hand, {"cells": 0, "requested": 0, "found": 0, "found_without_untouched": 0,
                                  "held": {p: 0 for p in PROTOCOLS}, "held_without_untouched": {p: 0 for p in PROTOCOLS},
                                  "last_resort": {k: {"grasps": 0, **{p: 0 for p in PROTOCOLS}}
                                                  for k in ("touched", "untouched")}})
        h["cells"] += 1
        h["requested"] += cell.requested
        for g in cell.grasps:
            untouched = g.checks.closing_check is False and untouched_after_closing(g.simulation["strict"])
            h["found"] += 1
            h["found_without_untouched"] += not untouched
            for p in PROTOCOLS:
                h["held"][p] += g.held(p)
                h["held_without_untouched"][p] += g.held(p) and not untouched
            if g.checks.closing_check is False:
                kind = h["last_resort"]["untouched" if untouched else "touched"]
                kind["grasps"] += 1
                for p in PROTOCOLS:
                    kind[p] += g.held(p)
    for h in out.values():
        h["sr_pct"] = {p: round(100 * h["held"][p] / h["requested"], 2) for p in PROTOCOLS}
        h["sr_without_untouched_pct"] = {p: round(100 * h["held_without_untouched"][p] / h["requested"], 2)
                                         for p in PROTOCOLS}
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("runs", nargs="+", type=Path)
    ap.add_argument("--out", type=Path)
    args = ap.parse_args()
    result = {str(r): summary(r) for r in args.runs}
    for run, hands in result.items():
        for hand, h in hands.items():
            lr = h["last_resort"]
            print(f"{run} {hand}: {h['cells']} cells, found {h['found']} -> {h['found_without_untouched']} "
                  f"/ {h['requested']}; last resort touched {lr['touched']['grasps']} (strict held "
                  f"{lr['touched']['strict']}, cotograsp {lr['touched']['cotograsp']}), untouched "
                  f"{lr['untouched']['grasps']} (strict {lr['untouched']['strict']}, cotograsp "
                  f"{lr['untouched']['cotograsp']}); SR strict {h['sr_pct']['strict']} -> "
                  f"{h['sr_without_untouched_pct']['strict']} %, cotograsp {h['sr_pct']['cotograsp']} -> "
                  f"{h['sr_without_untouched_pct']['cotograsp']} %")
    if args.out:
        tmp = args.out.with_suffix(".tmp")
        tmp.write_text(json.dumps(result, indent=2) + "\n")
        tmp.replace(args.out)


if __name__ == "__main__":
    main()
