"""`coto dataset`: grasp datasets at scale (local process pool or Ray)."""

from __future__ import annotations

import sys
from pathlib import Path

from cotograsp_sdk.dataset.run import DEFAULT_RETRIES, DEFAULT_TASK_TIMEOUT_S, run_dataset
from cotograsp_sdk.physics.protocol import PROTOCOLS


def register(sub) -> None:
    p = sub.add_parser("dataset", help="generate a grasp dataset: objects x topologies x N (local or Ray)")
    p.add_argument("--hand", required=True)
    p.add_argument("--objects", required=True, help="a set name, a folder, a .txt list or a file")
    p.add_argument("--limit", type=int, help="the first K objects only")
    p.add_argument("--topologies", default="all")
    p.add_argument("--per", type=int, default=4)
    p.add_argument("--out", required=True)
    p.add_argument("--sim", choices=sorted(PROTOCOLS), help="also run the physics check with this protocol")
    p.add_argument("--backend", choices=["local", "ray"], default="local")
    p.add_argument("--address", help="Ray: join this cluster (default: start a local Ray instance)")
    p.add_argument("--workers", type=int, help="worker processes / Ray actors (default: CPU count)")
    p.add_argument("--retries", type=int, default=DEFAULT_RETRIES, help="retries of a crashed or timed-out task")
    p.add_argument("--task-timeout", type=float, default=DEFAULT_TASK_TIMEOUT_S, help="seconds per task")
    p.add_argument("--seed", type=int, default=0)
    p.set_defaults(func=cmd_dataset)


def cmd_dataset(args) -> int:
    s = run_dataset(args.hand, args.objects, args.topologies, args.per, Path(args.out), args.sim, args.backend,
                    args.address, args.workers, args.seed, args.limit, args.retries, args.task_timeout)
    sr = f", {s['held']}/{s['grasps']} held ({args.sim})" if args.sim else ""
    print(f"tasks {s['done']}/{s['tasks']} done, {s['failed']} failed; {s['grasps']} grasps{sr}; this run: "
          f"{s['ran_now']} tasks, {s['grasps_now']} grasps in {s['wall_s']:.1f} s "
          f"({s['grasps_now'] / max(s['wall_s'], 1e-9):.2f} grasps/s) -> {Path(args.out) / 'manifest.json'}")
    if s["failed"]:
        print(f"warning: {s['failed']} tasks failed; see their errors in the manifest", file=sys.stderr)
    return 0
