"""`coto bench`: the benchmark suite, its report, and run comparison."""

from __future__ import annotations

import json
from pathlib import Path

from cotograsp_sdk.benchmark.report import compare
from cotograsp_sdk.benchmark.run import ABLATIONS, run
from cotograsp_sdk.errors import CotoError
from cotograsp_sdk.physics.protocol import PROTOCOLS
from cotograsp_sdk.plugins.registry import get_registry


def register(sub) -> None:
    p = sub.add_parser("bench", help="benchmark: synthesise, simulate and classify over an object set; report")
    p.add_argument("--hand", default="all", help="a hand name, a comma list, or all")
    p.add_argument("--objects", default="dev", help="a set name, a folder, a .txt list or a file")
    p.add_argument("--limit", type=int, help="the first K objects only")
    p.add_argument("--topologies", default="all", help="all, or a comma list like M3,M21")
    p.add_argument("--per", type=int, default=4, help="grasps per object and topology")
    p.add_argument("--protocol", default="cotograsp,strict", help=f"comma list of {', '.join(PROTOCOLS)}")
    p.add_argument("--ablation", default="none", choices=ABLATIONS)
    p.add_argument("--out", help="output folder (results.json, report.md, cells/)")
    p.add_argument("--resume", action="store_true", help="continue a run: finished cells are kept")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--workers", type=int, help="parallel processes (default: CPU count)")
    p.add_argument("--compare", nargs=2, metavar=("A", "B"), help="print two runs (folders or results.json) side by side")
    p.set_defaults(func=cmd_bench)


def _load(path: str) -> dict:
    p = Path(path)
    p = p / "results.json" if p.is_dir() else p
    if not p.is_file():
        raise CotoError(f"{path}: no results.json there")
    return json.loads(p.read_text())


def cmd_bench(args) -> int:
    if args.compare:
        print(compare(_load(args.compare[0]), _load(args.compare[1])))
        return 0
    if not args.out:
        raise CotoError("--out DIR is required (where results.json, report.md and the cells go)")
    hands = get_registry().names() if args.hand == "all" else [h.strip() for h in args.hand.split(",")]
    for h in hands:
        get_registry().get(h)
    protocols = tuple(x.strip() for x in args.protocol.split(","))
    bad = [x for x in protocols if x not in PROTOCOLS]
    if bad:
        raise CotoError(f"--protocol: unknown {bad}; valid: {', '.join(PROTOCOLS)}")
    res = run(hands, args.objects, args.limit, args.topologies, args.per, protocols, Path(args.out), args.resume,
              args.ablation, args.seed, args.workers)
    for hand, r in res["summary"].items():
        for proto in protocols:
            m = r[proto]
            print(f"{hand} {proto}: SR {100 * m['SR_per_topology_avg']:.2f} % (per-topology avg over compatible pairs), "
                  f"SR {100 * m['SR_all_attempts']:.2f} % (all attempts), TC {100 * m['TC']:.2f} %, H_SR {m['H_SR']:.2f}, "
                  f"H_TC {m['H_TC']:.2f}, coverage {m['coverage_after_filter']:.2f}")
        print(f"{hand}: {r['grasps_found']}/{r['attempts']} grasps found, label check {r['label_check_pass_rate']:.2f}, "
              f"force closure {r['force_closure_pass_rate']:.2f}, final check {r['final_check_pass_rate']:.2f}, "
              f"{r['seconds_per_grasp']:.2f} s per grasp")
    print(f"wrote {Path(args.out) / 'results.json'} and {Path(args.out) / 'report.md'}")
    return 0
