"""`coto simulate`: the PyBullet physics check of every grasp in a grasp file."""

from __future__ import annotations

from pathlib import Path

from cotograsp_cli.common import COMMAND_HELP, add_json_flag, add_protocol_flag, print_json, table


def register(sub) -> None:
    p = sub.add_parser("simulate", help=COMMAND_HELP["simulate"])
    p.add_argument("grasps")
    add_protocol_flag(p)
    p.add_argument("--out", help="write the grasp file with a 'simulation' entry per grasp (default: in place)")
    p.add_argument("--workers", type=int, help="parallel PyBullet clients (default: CPU count)")
    add_json_flag(p)
    p.set_defaults(func=cmd_simulate)


def cmd_simulate(args) -> int:
    from cotograsp_sdk.grasp_file import check_for_hand, read_grasp_file, write_grasp_file
    from cotograsp_sdk.io import ensure_writable

    ensure_writable(args.out or args.grasps)  # before minutes of simulation
    grasp_file = read_grasp_file(args.grasps)  # a bad file fails before torch and PyBullet load
    from cotograsp_sdk.hand import load_hand
    from cotograsp_sdk.physics.batch import simulate_grasps

    check_for_hand(grasp_file, load_hand(grasp_file.hand), f"grasp file {args.grasps}")
    results = simulate_grasps(grasp_file, Path(args.grasps).resolve().parent, args.protocol, args.workers)
    for g, r in zip(grasp_file.grasps, results):
        g.simulation[args.protocol] = r
    write_grasp_file(args.out or args.grasps, grasp_file)
    if args.json:
        print_json([r.model_dump(mode="json") for r in results])
    else:
        print(table([[i, "held" if r.success else "failed", r.reason, f"{max(r.displacement_m.values(), default=0) * 100:.2f}",
                      f"{r.max_contact_force_n:.1f}", f"{r.penetration_m * 1000:.1f}", r.contacts, f"{r.wall_s:.1f}"]
                     for i, r in enumerate(results)],
                    ["grasp", "outcome", "reason", "max move cm", "max force N", "penetration mm", "contacts", "wall s"]))
        ok = sum(r.success for r in results)
        print(f"\n{ok}/{len(results)} grasps held under the {args.protocol} protocol")
    return 0
