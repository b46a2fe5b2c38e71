"""Entry point of `coto`. Every error reaches the user through `main`'s single handler:
a message naming what was wrong and what would be valid, and a non-zero exit code."""

from __future__ import annotations

import argparse
import sys
import warnings

from cotograsp_sdk import __version__
from cotograsp_sdk.errors import CotoError
from cotograsp_cli import bench, dataset, embodiment, grasp, objects, simulate, topology, train

#: Command groups in the order `coto --help` lists them.
COMMAND_MODULES = [embodiment, topology, objects, train, grasp, simulate, bench, dataset]


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="coto",
        description="CoToGrasp SDK: grasps for robot hands conditioned on a contact topology.",
        epilog="Environment: COTO_HOME (default ~/.cotograsp) holds onboarded hands and caches; "
        "COTO_DISABLE_PLUGINS=name,... skips entry-point plugins.",
    )
    parser.add_argument("--version", action="version", version=f"cotograsp-sdk {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for module in COMMAND_MODULES:
        module.register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    warnings.simplefilter("default")
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except CotoError as err:
        print(f"error: {err}", file=sys.stderr)
        return err.exit_code
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
