"""`coto view`: a grasp file, or a hand, in the browser (viser; docs/viewer.md)."""

from __future__ import annotations

from cotograsp_sdk.errors import CotoError
from cotograsp_sdk.viewer.serve import DEFAULT_HOST, DEFAULT_PORT
from cotograsp_cli.common import COMMAND_HELP, add_protocol_flag


def register(sub) -> None:
    p = sub.add_parser("view", help=COMMAND_HELP["view"])
    p.add_argument("grasps", nargs="?", help="grasp JSON (docs/grasp_file.md)")
    p.add_argument("--hand", help="show this hand's zones, handprint and workspace instead of a grasp file")
    p.add_argument("--sim", action="store_true", help="replay the selected grasp's PyBullet run (preset: --protocol)")
    add_protocol_flag(p, help_suffix="; with --sim")
    p.add_argument("--host", default=DEFAULT_HOST, help=f"address to bind (default: {DEFAULT_HOST}, this machine only)")
    p.add_argument("--port", type=int, default=DEFAULT_PORT, help=f"port (default: {DEFAULT_PORT}; the next free one if taken)")
    p.add_argument("--stop-after", type=float, metavar="S", help="serve this many seconds, then exit (default: until Ctrl-C)")
    p.set_defaults(func=cmd_view)


def cmd_view(args) -> int:
    from pathlib import Path

    if (args.grasps is None) == (args.hand is None):
        raise CotoError("give a grasp file or --hand NAME (one of them)")
    if args.hand and args.sim:
        raise CotoError("--sim replays a grasp: give a grasp file, not --hand")
    if not 0 < args.port < 65536:
        raise CotoError(f"--port {args.port}: use 1..65535")
    if args.stop_after is not None and not args.stop_after > 0:
        raise CotoError(f"--stop-after {args.stop_after}: use a positive number of seconds")
    if args.hand:
        from cotograsp_sdk.plugins.registry import embodiment_of

        embodiment = embodiment_of(args.hand)  # a misnamed hand fails before torch loads
        from cotograsp_sdk.hand import Hand
        from cotograsp_sdk.viewer.hand_view import HandView
        from cotograsp_sdk.viewer.serve import serve

        hand = Hand(embodiment)
        return serve(lambda server: HandView(server, hand), args.host, args.port, args.stop_after)
    from cotograsp_sdk.grasp_file import read_grasp_file

    path = Path(args.grasps)
    read_grasp_file(path)  # a bad file fails before the server starts
    from cotograsp_sdk.viewer.grasp_view import GraspFileView
    from cotograsp_sdk.viewer.serve import serve

    return serve(lambda server: GraspFileView(server, path, args.protocol if args.sim else None), args.host, args.port,
                 args.stop_after)
