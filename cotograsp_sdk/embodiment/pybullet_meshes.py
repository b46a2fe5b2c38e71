"""Meshes the physics check can load: PyBullet's URDF importer reads only some formats.

Measured on pybullet 3.2.7: a URDF naming an OBJ, STL or DAE mesh loads; GLB and PLY are
refused ("invalid mesh filename extension") and the whole URDF fails to load, visual
elements included; so does a `package://` mesh URI (the example-robot-data Allegro's visual
meshes). Other formats trimesh reads (the handprint is sampled with trimesh, so they pass the
rest of validation) are converted once, to OBJ next to the original, and URIs made relative,
when the hand is added to the local store; `validate` checks that the hand so changed loads.
"""

from __future__ import annotations

import os
import re
import shutil
import tempfile
from pathlib import Path

import pybullet as p
import trimesh

from cotograsp_sdk.embodiment.loading import Embodiment
from cotograsp_sdk.errors import SpecError
from cotograsp_sdk.kinematics.collision_geometry import mesh_files, parse_urdf, resolve_mesh

#: Mesh suffixes pybullet 3.2.7's URDF importer reads (lower case).
PYBULLET_MESH_SUFFIXES = (".obj", ".stl", ".dae")
#: Suffix given to a converted mesh's file: `hand.glb` -> `hand.glb.obj`, never clashing with
#: a mesh of the same stem the URDF names already.
CONVERTED_SUFFIX = ".obj"


def unreadable_meshes(urdf_path: Path) -> dict[str, Path]:
    """Mesh filenames as the URDF writes them (collision and visual) that PyBullet cannot load
    -> the file each resolves to: formats it does not read, and `package://` or `file://`
    URIs, which it does not resolve (the SDK does: collision_geometry.resolve_mesh)."""
    found = {}
    for link in parse_urdf(urdf_path).robot.links:
        for el in [*link.collisions, *link.visuals]:
            mesh = el.geometry.mesh if el.geometry is not None else None
            if mesh is not None and (not mesh.filename.lower().endswith(PYBULLET_MESH_SUFFIXES) or "://" in mesh.filename):
                found[mesh.filename] = resolve_mesh(urdf_path, mesh.filename)
    return found


def convert_meshes(emb: Embodiment, urdf_path: Path) -> list[str]:
    """Make every mesh of the URDF at urdf_path (a copy of the hand's, changed in place)
    loadable by PyBullet: formats it does not read converted to OBJ next to the original, and
    every such mesh named by its path relative to the URDF. Returns the names changed. A mesh
    trimesh cannot read either is a SpecError naming it."""
    meshes = unreadable_meshes(urdf_path)
    if not meshes:
        return []
    text = urdf_path.read_text()
    for written, path in meshes.items():
        if not path.name.lower().endswith(PYBULLET_MESH_SUFFIXES):
            converted = path.with_name(path.name + CONVERTED_SUFFIX)
            try:
                mesh = trimesh.load(path, force="mesh")
                if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
                    raise ValueError("no triangles in it")
                mesh.export(converted, file_type="obj")
            except Exception as err:  # noqa: BLE001 - trimesh's readers raise many kinds
                raise SpecError(str(emb.spec_path), [(emb.line_of("urdf"), "urdf",
                    f"mesh {written!r} ({path.name}) is in a format PyBullet cannot load and could not be converted "
                    f"to OBJ ({err}); give the URDF {', '.join(PYBULLET_MESH_SUFFIXES)} meshes")]) from None
            path = converted
        relative = os.path.relpath(path, urdf_path.parent)
        text = re.sub(rf'filename="{re.escape(written)}"', f'filename="{relative}"', text)
    urdf_path.write_text(text)
    return sorted(meshes)


def check_loads(emb: Embodiment) -> list[str]:
    """The hand loads into PyBullet, after converting the meshes `add` would convert (in a
    scratch copy; the user's files are untouched). Returns the meshes that need converting."""
    with tempfile.TemporaryDirectory(prefix="coto-pybullet-") as tmp:
        copy = Path(tmp)
        for f in [emb.urdf_path, *mesh_files(emb.urdf_path)]:  # inside the folder: HandModel checked
            (copy / f.relative_to(emb.folder)).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(f, copy / f.relative_to(emb.folder))
        urdf = copy / emb.urdf_path.relative_to(emb.folder)
        converted = convert_meshes(emb, urdf)
        client = p.connect(p.DIRECT)
        try:
            p.loadURDF(str(urdf), useFixedBase=True, physicsClientId=client)
        except p.error as err:
            raise SpecError(str(emb.spec_path), [(emb.line_of("urdf"), "urdf",
                f"PyBullet (the physics check) cannot load {emb.spec.urdf}: {err}; its mesh formats must be "
                f"{', '.join(PYBULLET_MESH_SUFFIXES)} or readable by trimesh")]) from None
        finally:
            p.disconnect(client)
    return converted
