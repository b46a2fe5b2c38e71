"""Entry point of `coto`. Every error reaches the user through `main`'s single handler:
a message naming what was wrong and what would be valid, and an exit code from the table
in cotograsp_sdk/errors.py (docs/cli.md).

Only the chosen command's module is imported (torch, trimesh and PyBullet load with it), so
`coto --help` and `coto --version` answer at once."""

from __future__ import annotations

import argparse
import importlib
import signal
import sys
import warnings

from cotograsp_sdk import __version__
from cotograsp_sdk.errors import EXIT_INTERRUPTED, CotoError
from cotograsp_cli.common import COMMAND_HELP

#: Command -> the module that registers it, in the order `coto --help` lists them
#: (one-line help texts: common.COMMAND_HELP).
COMMANDS = {
    "embodiment": "cotograsp_cli.embodiment",
    "topology": "cotograsp_cli.topology",
    "classify": "cotograsp_cli.topology",
    "objects": "cotograsp_cli.objects",
    "train": "cotograsp_cli.train",
    "grasp": "cotograsp_cli.grasp",
    "simulate": "cotograsp_cli.simulate",
    "bench": "cotograsp_cli.bench",
    "dataset": "cotograsp_cli.dataset",
    "view": "cotograsp_cli.view",
}


def build_parser(argv: list[str] | None = None, full: bool = False) -> argparse.ArgumentParser:
    """The parser; only the command named in `argv` (or every command, with full=True) gets
    its flags, the others are listed with their help line."""
    parser = argparse.ArgumentParser(
        prog="coto",
        description="CoToGrasp SDK: grasps for robot hands conditioned on a contact topology.",
        epilog="Environment: COTO_HOME (default ~/.cotograsp) holds onboarded hands and caches; "
        "COTO_DISABLE_PLUGINS=name,... skips entry-point plugins. Exit codes: 0 ok, 1 bad input, 2 usage, "
        "3 nothing found, 4 some bench cells or dataset tasks failed, 130 interrupted.",
    )
    parser.add_argument("--version", action="version", version=f"cotograsp-sdk {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    chosen = next((a for a in (argv or []) if not a.startswith("-")), None)
    wanted = set(COMMANDS.values()) if full else {COMMANDS.get(chosen)}
    for name, module in COMMANDS.items():
        if name in sub.choices:
            continue  # registered with its module's other command (topology + classify)
        if module in wanted:
            importlib.import_module(module).register(sub)
        else:
            sub.add_parser(name, help=COMMAND_HELP[name])
    return parser


def _terminated(signum, frame) -> None:
    # SIGTERM (a job scheduler's, or `kill`) stops a command as Ctrl-C does: a bench or dataset
    # run saves its manifest with the running units back to pending, so --resume loses nothing.
    raise KeyboardInterrupt


def main(argv: list[str] | None = None) -> int:
    warnings.simplefilter("default")
    signal.signal(signal.SIGTERM, _terminated)
    argv = sys.argv[1:] if argv is None else argv
    parser = build_parser(argv)
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except CotoError as err:
        print(f"error: {err}", file=sys.stderr)
        return err.exit_code
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED


if __name__ == "__main__":
    sys.exit(main())
