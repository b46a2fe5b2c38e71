"""Hostile files, made by the tests themselves: a scratch copy of the Allegro hand to edit,
meshes, and snapshots of what a command wrote."""

from __future__ import annotations

import os
import re
from pathlib import Path

import trimesh

from helpers import copy_builtin

#: The Allegro palm's collision box (allegro_hand_right.urdf), replaced by a mesh in some cases.
PALM_BOX = '<collision><origin xyz="-0.0093 0 -0.0475" rpy="0 0 0"/><geometry><box size="0.0408 0.113 0.095"/></geometry></collision>'
PALM_EXTENTS_M = (0.0408, 0.113, 0.095)


def scratch_hand(folder: Path, name: str = "hostile", yaml_edit=None, urdf_edit=None) -> Path:
    """A copy of the built-in Allegro hand named `name` in `folder`, its YAML and URDF text
    passed through the edits; returns the YAML path."""
    yaml_path = copy_builtin("allegro", folder)
    text = yaml_path.read_text().replace("name: allegro", f"name: {name}")
    yaml_path.write_text(yaml_edit(text) if yaml_edit else text)
    urdf = folder / "allegro_hand_right.urdf"
    if urdf_edit:
        urdf.write_text(urdf_edit(urdf.read_text()))
    return yaml_path


def palm_mesh(path: Path, scale: float = 1.0) -> Path:
    """The palm box as an STL file, `scale` times its size in metres (1000: millimetres)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    trimesh.creation.box(extents=[e * scale for e in PALM_EXTENTS_M]).export(path)
    return path


def with_palm_mesh(filename: str):
    """A URDF edit: the palm's collision box becomes <mesh filename=...>."""
    mesh = PALM_BOX.replace('<box size="0.0408 0.113 0.095"/>', f'<mesh filename="{filename}"/>')
    return lambda text: text.replace(PALM_BOX, mesh, 1)


def set_yaml_value(key: str, value: str):
    """A YAML edit: the first `key: <number>` gets `value`."""
    return lambda text: re.sub(rf"({re.escape(key)}: )[-0-9.e]+", rf"\g<1>{value}", text, count=1)


def billion_laughs(levels: int = 9, width: int = 10) -> str:
    """YAML whose aliases expand to width**levels values."""
    lines = ['a0: &a0 "lol"']
    for i in range(1, levels + 1):
        lines.append(f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * width) + "]")
    return "schema_version: 1\n" + "\n".join(lines) + f"\nname: *a{levels}\n"


def tree(root: Path) -> set[str]:
    """Every path under `root` (relative), to check what a command wrote."""
    if not root.exists():
        return set()
    return {str(p.relative_to(root)) for p in root.rglob("*")}


def fifo(path: Path) -> Path:
    """A named pipe: a non-regular file that is safe to point an --out at (never /dev/null:
    a broken writer would replace the machine's /dev/null with a plain file)."""
    os.mkfifo(path)
    return path
