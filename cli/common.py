"""Shared CLI plumbing: uniform flags (read from the SDK's option models), JSON output, tables.

This module and the command modules import only light SDK modules at start; torch, trimesh
and PyBullet are imported inside the commands, so `coto --help` answers at once."""

from __future__ import annotations

import json
import sys

from cotograsp_sdk.physics.protocol import PROTOCOLS

#: One-line help of each command (`coto --help` lists these without importing the commands).
COMMAND_HELP = {
    "dataset": "generate a grasp dataset: objects x topologies x N (local or Ray)",
    "bench": "benchmark: synthesise, simulate and classify over an object set; report",
    "simulate": "PyBullet physics check of the grasps in a grasp file",
    "grasp": "synthesise grasps with a requested contact topology",
    "objects": "object sets and object inspection",
    "embodiment": "list, inspect, render, validate, add and remove hands",
    "topology": "the contact-topology templates M1..M21, per hand",
    "classify": "recognise the contact topology of each grasp in a grasp file",
    "train": "train the contact network of a hand from its own surface (resumable)",
    "view": "web viewer of a grasp file (or of a hand) on http://127.0.0.1",
}

#: The default physics-check preset: `strict` (realistic friction and load) is the headline;
#: `cotograsp` is kept for comparison with the paper.
DEFAULT_PROTOCOL = "strict"


def add_json_flag(p) -> None:
    p.add_argument("--json", action="store_true", help="print machine-readable JSON (docs/cli.md) instead of a table")


def add_protocol_flag(p, several: bool = False, default: str = DEFAULT_PROTOCOL, help_suffix: str = "") -> None:
    """`--protocol`: the one spelling wherever physics runs. several=True takes a comma list."""
    from cotograsp_sdk.physics.protocol import CLOSINGS, Protocol

    names = ", ".join(sorted(PROTOCOLS))
    closing = (f"; PRESET:{'|'.join(CLOSINGS)} picks the closing (default {Protocol.closing}); a trailing +rest "
               f"ends each push once the object is at rest (2-6x faster, a few outcomes differ: docs/physics.md)")
    if several:
        p.add_argument("--protocol", default=default, type=_protocol_list,
                       help=f"physics-check presets, a comma list of {names} (default: {default}){closing}{help_suffix}")
    else:
        p.add_argument("--protocol", default=default, type=_protocol_name,
                       help=f"physics-check preset, one of {names} (default: {default}){closing}{help_suffix}")


def _protocol_name(text: str) -> str:
    import argparse

    from cotograsp_sdk.errors import UnknownNameError
    from cotograsp_sdk.physics.protocol import protocol

    try:
        protocol(text.strip())
    except UnknownNameError as err:
        raise argparse.ArgumentTypeError(str(err)) from None
    return text.strip()


def _protocol_list(text: str) -> tuple[str, ...]:
    import argparse

    names = tuple(_protocol_name(x) for x in text.split(",") if x.strip())
    if not names:
        raise argparse.ArgumentTypeError(f"no protocol in {text!r}; valid: {', '.join(sorted(PROTOCOLS))}")
    return names


def add_device_flag(p) -> None:
    """`--device`: where synthesis runs; default and help from SynthesisOptions.device."""
    from cotograsp_sdk.synthesis.options import SynthesisOptions

    p.add_argument("--device", default=option_default(SynthesisOptions, "device"),
                   help=option_help(SynthesisOptions, "device"))


def checked_device(name: str) -> str:
    """`name` when it is a valid SynthesisOptions.device that this machine has, else a CotoError
    naming --device and what would be valid: checked before anything loads or runs."""
    from cotograsp_sdk.device import check_device
    from cotograsp_sdk.options import validated
    from cotograsp_sdk.synthesis.options import SynthesisOptions

    validated(SynthesisOptions, {"device": name}, flag=lambda f: "--" + f)
    check_device(name)
    return name


def option_help(model, field: str) -> str:
    """A model field's description and default, for a flag's help text."""
    info = model.model_fields[field]
    default = info.default if not isinstance(info.default, tuple) else ",".join(info.default)
    return f"{info.description} (default: {default})"


def option_default(model, field: str):
    return model.model_fields[field].default


def print_json(data) -> None:
    json.dump(data, sys.stdout, indent=2)
    sys.stdout.write("\n")


def table(rows: list[list[str]], header: list[str]) -> str:
    widths = [max(len(str(r[i])) for r in [header, *rows]) for i in range(len(header))]
    fmt = "  ".join(f"{{:<{w}}}" for w in widths)
    lines = [fmt.format(*header), fmt.format(*("-" * w for w in widths))]
    lines += [fmt.format(*map(str, r)) for r in rows]
    return "\n".join(line.rstrip() for line in lines)
