"""How well what the closing already knows predicts a strict hold, from a `coto bench` run's records.

The strict simulation counts the hand-object contact points after the closing and settling, before
the first push (SimulationRecord.contacts; physics/simulate.py), and the fingers touching then. The
synthesis's closing check runs the same steps, so a rule on these numbers could be applied there.
For the grasps the closing kept (the returned lost ones left out), per hand: strict SR by contact
points and by touching fingers, and what a rule "fewer than K points: set aside" would set aside.

    .venv/bin/python benchmarks/closing_contacts.py runs/dev25x4_allegro_pb30 [...] [--out F.json]
"""

from __future__ import annotations

import argparse
from pathlib import Path

from compare_cells import cells_of

from cotograsp_sdk.io import atomic_write_json
from cotograsp_sdk.topology.templates import default_templates

#: contact-point bins (inclusive bounds); the last is open-ended
CONTACT_BINS = ((1, 3), (4, 5), (6, 7), (8, 9), (10, None))
#: thresholds K of the rule "fewer than K contact points after the closing"
RULE_THRESHOLDS = (3, 4, 5, 6)


def _rate(held: int, n: int) -> float | None:
    return round(100 * held / n, 1) if n else None


def summary(run: Path) -> dict:
    """Per hand: SR by contact points and touching fingers, and each rule's split, all and per
    topology group (the count is not just the group: precision grasps touch with fewer points)."""
    groups = {t.id: t.group for t in default_templates()}
    kept: dict[str, list[tuple[int, int, bool, str]]] = {}  # hand -> (contacts, fingers touching, held, group)
    for (hand, _, topology), cell in sorted(cells_of(run).items()):
        for g in cell.grasps:
            sim = g.simulation.get("strict")
            if sim is None or g.checks.closing_check is False:
                continue
            kept.setdefault(hand, []).append((sim.contacts, sim.touching_fingers, sim.success, groups[topology]))
    out: dict = {}
    for hand, rows in kept.items():
        h = out[hand] = {"grasps": len(rows), "by_contacts": [], "by_touching_fingers": [], "rule": []}
        for lo, hi in CONTACT_BINS:
            sel = [ok for n, _, ok, _ in rows if n >= lo and (hi is None or n <= hi)]
            h["by_contacts"].append({"contacts": f"{lo}-{hi}" if hi else f">={lo}", "grasps": len(sel),
                                     "share_pct": _rate(len(sel), len(rows)), "sr_pct": _rate(sum(sel), len(sel))})
        for f in sorted({f for _, f, _, _ in rows}):
            sel = [ok for _, ff, ok, _ in rows if ff == f]
            h["by_touching_fingers"].append({"fingers": f, "grasps": len(sel), "sr_pct": _rate(sum(sel), len(sel))})
        for k in RULE_THRESHOLDS:
            for group in ["all", *sorted({g for *_, g in rows})]:
                mine = [r for r in rows if group in ("all", r[3])]
                below = [ok for n, _, ok, _ in mine if n < k]
                rest = [ok for n, _, ok, _ in mine if n >= k]
                h["rule"].append({"fewer_than": k, "group": group, "set_aside": len(below),
                                  "set_aside_pct": _rate(len(below), len(mine)),
                                  "set_aside_sr_pct": _rate(sum(below), len(below)),
                                  "rest_sr_pct": _rate(sum(rest), len(rest))})
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("runs", nargs="+", type=Path)
    ap.add_argument("--out", type=Path)
    args = ap.parse_args()
    result = {r.name: summary(r) for r in args.runs}
    for run, hands in result.items():
        for hand, h in hands.items():
            bins = ", ".join(f"{b['contacts']}: {b['grasps']} at {b['sr_pct']} %" for b in h["by_contacts"])
            print(f"{run} {hand}: {h['grasps']} kept grasps; strict SR by contact points {bins}")
            for r in h["rule"]:
                print(f"  fewer than {r['fewer_than']}, {r['group']}: {r['set_aside']} set aside ({r['set_aside_pct']} %, "
                      f"SR {r['set_aside_sr_pct']} %), the rest SR {r['rest_sr_pct']} %")
    if args.out:
        atomic_write_json(args.out, result)


if __name__ == "__main__":
    main()
