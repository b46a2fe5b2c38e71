"""`coto simulate`: the PyBullet physics check of every grasp in a grasp file."""

from __future__ import annotations

from pathlib import Path

from cotograsp_sdk.grasp_file import read_grasp_file, write_grasp_file
from cotograsp_sdk.physics.batch import simulate_grasps
from cotograsp_sdk.physics.protocol import PROTOCOLS
from cotograsp_cli.common import print_json, table


def register(sub) -> None:
    p = sub.add_parser("simulate", help="PyBullet physics check of the grasps in a grasp file")
    p.add_argument("grasps")
    p.add_argument("--protocol", default="cotograsp", choices=sorted(PROTOCOLS))
    p.add_argument("--out", help="write the grasp file with a 'simulation' entry per grasp (default: in place)")
    p.add_argument("--workers", type=int, help="parallel PyBullet clients (default: CPU count)")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_simulate)


def cmd_simulate(args) -> int:
    data = read_grasp_file(args.grasps)
    results = simulate_grasps(data, Path(args.grasps).resolve().parent, args.protocol, args.workers)
    for g, r in zip(data["grasps"], results):
        g.setdefault("simulation", {})[args.protocol] = r
    write_grasp_file(args.out or args.grasps, {k: v for k, v in data.items() if k not in ("format", "format_version")})
    if args.json:
        print_json(results)
    else:
        print(table([[i, "held" if r["success"] else "failed", r["reason"], f"{max(r['displacement_m'].values(), default=0) * 100:.2f}",
                      f"{r['max_contact_force_n']:.1f}", f"{r['penetration_m'] * 1000:.1f}", r["contacts"], f"{r['wall_s']:.1f}"]
                     for i, r in enumerate(results)],
                    ["grasp", "outcome", "reason", "max move cm", "max force N", "penetration mm", "contacts", "wall s"]))
        ok = sum(r["success"] for r in results)
        print(f"\n{ok}/{len(results)} grasps held under the {args.protocol} protocol")
    return 0
