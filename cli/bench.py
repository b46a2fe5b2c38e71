"""`coto bench`: the benchmark suite, its report, and run comparison."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from cotograsp_sdk.errors import EXIT_UNITS_FAILED, CotoError
from cotograsp_sdk.synthesis.options import ABLATIONS
from cotograsp_cli.common import COMMAND_HELP, add_device_flag, checked_device, add_json_flag, add_protocol_flag, print_json

#: Both presets: `strict` is the headline, `cotograsp` compares with the paper.
DEFAULT_PROTOCOLS = "strict,cotograsp"


def register(sub) -> None:
    from cotograsp_sdk.engine.runner import DEFAULT_RETRIES, DEFAULT_UNIT_TIMEOUT_S

    p = sub.add_parser("bench", help=COMMAND_HELP["bench"])
    p.add_argument("--hand", default="all", help="a hand name, a comma list, or all (default: all)")
    p.add_argument("--objects", default="dev", help="a set name, a folder, a .txt list or a file (default: dev)")
    p.add_argument("--limit", type=int, help="the first K objects only (K >= 1)")
    p.add_argument("--topologies", default="all", help="all, or a comma list like M3,M21 (default: all)")
    p.add_argument("--per", type=int, default=4, help="grasps per object and topology (default: 4)")
    add_protocol_flag(p, several=True, default=DEFAULT_PROTOCOLS)
    p.add_argument("--ablation", default="none", choices=list(ABLATIONS), help="pipeline variant (default: none)")
    p.add_argument("--weights", help="network checkpoint of every cell, for one --hand: a path, or 'universal' "
                                      "(default: each hand's own network)")
    p.add_argument("--out", help="output folder (results.json, report.md, manifest.json, units/)")
    p.add_argument("--resume", action="store_true", help="continue a run: finished cells are kept")
    p.add_argument("--seed", type=int, default=0, help="random seed, >= 0 (default: 0)")
    p.add_argument("--workers", type=int, help="parallel processes (default: CPU count)")
    p.add_argument("--retries", type=int, default=DEFAULT_RETRIES, help=f"retries of a crashed or timed-out cell (default: {DEFAULT_RETRIES})")
    p.add_argument("--cell-timeout", type=float, default=DEFAULT_UNIT_TIMEOUT_S,
                   help=f"seconds per cell (default: {DEFAULT_UNIT_TIMEOUT_S:.0f})")
    add_device_flag(p)
    p.add_argument("--compare", nargs=2, metavar=("A", "B"), help="print two runs (folders or results.json) side by side")
    add_json_flag(p)
    p.set_defaults(func=cmd_bench)


def _load(path: str) -> dict:
    p = Path(path)
    p = p / "results.json" if p.is_dir() else p
    if not p.is_file():
        raise CotoError(f"{path}: no results.json there")
    try:
        data = json.loads(p.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as err:
        raise CotoError(f"{p}: not valid JSON ({err}); rerun the bench to rewrite it") from None
    if not isinstance(data, dict) or not isinstance(data.get("summary"), dict) or not isinstance(data.get("protocols"), list):
        raise CotoError(f"{p}: not a `coto bench` results.json (no summary/protocols)")
    return data


def _checked_weights(weights: str | None, hands: list[str]) -> str | None:
    """--weights as the cells will load it (an absolute path, or "universal"), checked before any cell
    runs: it must exist and suit the hand (a checkpoint is trained for one hand)."""
    if weights is None:
        return None
    from cotograsp_sdk.hand import load_hand
    from cotograsp_sdk.network.inference import ContactPredictor, checkpoint_for
    from cotograsp_sdk.network.universal import UNIVERSAL

    if weights != UNIVERSAL and len(hands) != 1:
        raise CotoError(f"--weights {weights}: a checkpoint is for one hand; name it alone in --hand (got {', '.join(hands)})")
    for h in hands:
        hand = load_hand(h)
        path = checkpoint_for(hand, weights)
        if not path.is_file():
            raise CotoError(f"--weights {weights}: no checkpoint at {path}")
        ContactPredictor(hand, weights)  # refuses one trained for another hand, naming both
    return weights if weights == UNIVERSAL else str(Path(weights).resolve())


def cmd_bench(args) -> int:
    from cotograsp_sdk.benchmark.report import compare, compare_rows
    from cotograsp_sdk.benchmark.run import run
    from cotograsp_sdk.plugins.registry import get_registry

    if args.compare:
        a, b = _load(args.compare[0]), _load(args.compare[1])
        if args.json:
            print_json(compare_rows(a, b))
        else:
            print(compare(a, b))
        return 0
    if not args.out:
        raise CotoError("--out DIR is required (where results.json, report.md and the cells go)")
    if args.limit is not None and args.limit < 1:
        raise CotoError(f"--limit must be at least 1, got {args.limit}")
    if args.seed < 0:
        raise CotoError(f"--seed must be >= 0, got {args.seed}")
    hands = get_registry().names() if args.hand == "all" else [h.strip() for h in args.hand.split(",")]
    for h in hands:
        get_registry().get(h)
    checked_device(args.device)  # a GPU asked for must exist before any cell runs
    weights = _checked_weights(args.weights, hands)
    protocols = args.protocol  # a tuple (common._protocol_list), the default included
    res = run(hands, args.objects, args.limit, args.topologies, args.per, protocols, Path(args.out), args.resume,
              args.ablation, args.seed, args.workers, retries=args.retries, timeout_s=args.cell_timeout,
              weights=weights, device=args.device)
    if args.json:
        print_json(res)
    else:
        for hand, r in res["summary"].items():
            for proto in protocols:
                m = r[proto]
                print(f"{hand} {proto}: SR {100 * m['SR_all_attempts']:.2f} % (all attempts), SR {100 * m['SR_per_topology_avg']:.2f} % "
                      f"(per-topology avg over compatible pairs), TC {100 * m['TC']:.2f} %, H_SR {m['H_SR']:.2f}, "
                      f"H_TC {m['H_TC']:.2f}, coverage {m['coverage_after_filter']:.2f}")
            rate = lambda v: "-" if v is None else f"{v:.2f}"  # noqa: E731
            print(f"{hand}: {r['grasps_found']}/{r['attempts']} grasps found, label check {rate(r['label_check_pass_rate'])}, "
                  f"force closure {rate(r['force_closure_pass_rate'])}, final check {rate(r['final_check_pass_rate'])}, "
                  f"{r['seconds_per_grasp']:.2f} s per grasp")
        print(f"wrote {Path(args.out) / 'results.json'} and {Path(args.out) / 'report.md'}")
    if res["cells_failed"]:
        print(f"warning: {res['cells_failed']} cells failed after their retries; see manifest.json", file=sys.stderr)
        return EXIT_UNITS_FAILED
    return 0
