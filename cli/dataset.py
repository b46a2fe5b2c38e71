"""`coto dataset`: grasp datasets at scale (local process pool or Ray)."""

from __future__ import annotations

import sys
from pathlib import Path

from cotograsp_sdk.errors import EXIT_UNITS_FAILED, CotoError
from cotograsp_cli.common import COMMAND_HELP, add_device_flag, checked_device, add_json_flag, add_protocol_flag, print_json


def register(sub) -> None:
    from cotograsp_sdk.engine.runner import BACKENDS, DEFAULT_RETRIES, DEFAULT_UNIT_TIMEOUT_S

    p = sub.add_parser("dataset", help=COMMAND_HELP["dataset"])
    p.add_argument("--hand", required=True)
    p.add_argument("--objects", required=True, help="a set name, a folder, a .txt list or a file")
    p.add_argument("--limit", type=int, help="the first K objects only (K >= 1)")
    p.add_argument("--topologies", default="all", help="all, or a comma list like M3,M21 (default: all)")
    p.add_argument("--per", type=int, default=4, help="grasps per object and topology (default: 4)")
    p.add_argument("--out", required=True)
    add_protocol_flag(p, default=None, help_suffix="; given, every grasp is checked in PyBullet")
    p.add_argument("--backend", choices=list(BACKENDS), default="local", help="(default: local)")
    p.add_argument("--address", help="Ray: join this cluster (default: start a local Ray instance)")
    p.add_argument("--workers", type=int, help="worker processes / Ray actors (default: CPU count)")
    p.add_argument("--retries", type=int, default=DEFAULT_RETRIES, help=f"retries of a crashed or timed-out task (default: {DEFAULT_RETRIES})")
    p.add_argument("--task-timeout", type=float, default=DEFAULT_UNIT_TIMEOUT_S,
                   help=f"seconds per task (default: {DEFAULT_UNIT_TIMEOUT_S:.0f})")
    add_device_flag(p)
    p.add_argument("--seed", type=int, default=0, help="random seed, >= 0 (default: 0)")
    add_json_flag(p)
    p.set_defaults(func=cmd_dataset)


def cmd_dataset(args) -> int:
    from cotograsp_sdk.dataset.run import run_dataset

    if args.limit is not None and args.limit < 1:
        raise CotoError(f"--limit must be at least 1, got {args.limit}")
    if args.seed < 0:
        raise CotoError(f"--seed must be >= 0, got {args.seed}")
    checked_device(args.device)  # a GPU asked for must exist before any task runs
    s = run_dataset(args.hand, args.objects, args.topologies, args.per, Path(args.out), args.protocol, args.backend,
                    args.address, args.workers, args.seed, args.limit, args.retries, args.task_timeout,
                    device=args.device)
    if args.json:
        print_json({**s, "manifest": str(Path(args.out) / "manifest.json")})
    else:
        sr = f", {s['held']}/{s['grasps']} held ({args.protocol})" if args.protocol else ""
        print(f"tasks {s['done']}/{s['tasks']} done, {s['failed']} failed; {s['grasps']} grasps{sr}; this run: "
              f"{s['ran_now']} tasks, {s['grasps_now']} grasps in {s['wall_s']:.1f} s "
              f"({s['grasps_now'] / max(s['wall_s'], 1e-9):.2f} grasps/s) -> {Path(args.out) / 'manifest.json'}")
    if s["failed"]:
        print(f"warning: {s['failed']} tasks failed; see their errors in the manifest", file=sys.stderr)
        return EXIT_UNITS_FAILED
    return 0
