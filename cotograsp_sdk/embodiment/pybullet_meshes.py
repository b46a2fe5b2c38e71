"""The physics URDF: the hand as PyBullet must be given it to collide like the SDK's hand.

The SDK samples the handprint from each link's own collision mesh (trimesh); PyBullet's URDF
importer differs in four ways, each measured on pybullet 3.2.7:

- it reads only OBJ, STL and DAE meshes: a GLB or PLY mesh ("invalid mesh filename
  extension"), visual elements included, makes the whole URDF fail to load;
- it does not resolve `package://` mesh URIs (the example-robot-data Allegro's visual meshes);
- it gives a link without <inertial> a mass of 1 kg (MASSLESS_LINK_KG);
- it collides with each collision mesh's convex hull. The SDK takes a mesh whose hull stays on
  its surface as that hull too (kinematics/collision_geometry.py: the Fourier palm is a hollow
  shell, and its inner walls had put handprint points up to 13 mm inside the hull, so objects
  placed against them were thrown 7-13 cm before the fingers closed); a mesh whose hull strays
  is truly concave, and PyBullet is given its convex parts.

`coto embodiment add` therefore writes, next to the stored URDF (which stays byte for byte the
user's, so its spec hash and any checkpoint trained on it hold), `NAME.pybullet.urdf`:
massless links given a small inertial, visual elements dropped (the check runs without a
display), every collision mesh named by its path relative to the URDF, meshes PyBullet cannot
read converted to OBJ, and a collision mesh whose hull strays from its surface by more than
HULL_STRAY_M replaced by its convex parts (VHACD, as for objects). The physics check loads it
where it exists (Embodiment.physics_urdf_path). `validate` builds one without the
decomposition (the slow part) in a scratch folder and loads it.
"""

from __future__ import annotations

import os
import shutil
import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path

import pybullet as p
import trimesh

from cotograsp_sdk.embodiment.loading import PHYSICS_URDF_SUFFIX, Embodiment
from cotograsp_sdk.errors import SpecError
from cotograsp_sdk.kinematics.collision_geometry import HULL_STRAY_M, hull_stray_m, mesh_files, resolve_mesh

#: Mesh suffixes pybullet 3.2.7's URDF importer reads (lower case).
PYBULLET_MESH_SUFFIXES = (".obj", ".stl", ".dae")
#: Folder (next to the URDF) of the meshes the physics URDF adds: converted ones, convex parts.
PARTS_FOLDER = "pybullet_parts"
#: Mass (kg) and principal inertia (kg m^2) given to a link the URDF leaves without <inertial>
#: (frames such as fingertip markers): PyBullet gives it 1 kg and 1 kg m^2, and the Fourier
#: hand's five massless tip links, 1 kg each on 3-7 g fingers, struck the 0.1 kg object with
#: 500-13,000 N. 1 g is below its lightest real link (1.9 g).
MASSLESS_LINK_KG = 0.001
MASSLESS_LINK_INERTIA = 1e-9
#: VHACD settings for hand links: fewer parts than for objects (every part is one more shape
#: per link in every contact query of the physics check); 16 parts bring the Fourier palm
#: within 2 mm of its surface.
LINK_VHACD_PARAMS = {"maxConvexHulls": 16, "resolution": 200_000}


def _fail(emb: Embodiment, msg: str) -> SpecError:
    return SpecError(str(emb.spec_path), [(emb.line_of("urdf"), "urdf", msg)])


def write_physics_urdf(emb: Embodiment, urdf_path: Path, decompose: bool = True) -> dict:
    """Write the physics URDF (module docstring) for the URDF at urdf_path, a copy of the
    hand's files; meshes are resolved next to it. Returns what was changed: meshes converted,
    links decomposed (with their part counts), visual elements dropped."""
    try:
        tree = ET.parse(urdf_path)
    except ET.ParseError as err:
        raise _fail(emb, f"cannot parse {urdf_path.name}: {err}") from None
    parts_dir = urdf_path.parent / PARTS_FOLDER
    report: dict = {"converted": [], "decomposed": {}, "visuals_dropped": 0, "inertials_added": 0}
    for link in tree.getroot().iter("link"):
        if link.find("inertial") is None:  # PyBullet would give it 1 kg (module docstring)
            inertial = ET.SubElement(link, "inertial")
            ET.SubElement(inertial, "mass", value=f"{MASSLESS_LINK_KG:g}")
            ET.SubElement(inertial, "inertia", ixx=f"{MASSLESS_LINK_INERTIA:g}", iyy=f"{MASSLESS_LINK_INERTIA:g}",
                          izz=f"{MASSLESS_LINK_INERTIA:g}", ixy="0", ixz="0", iyz="0")
            report["inertials_added"] += 1
        for visual in link.findall("visual"):
            link.remove(visual)
            report["visuals_dropped"] += 1
        for k, collision in enumerate(link.findall("collision")):
            mesh_el = collision.find("geometry/mesh")
            if mesh_el is None:
                continue
            written = mesh_el.get("filename", "")
            path = resolve_mesh(urdf_path, written)
            readable = path.name.lower().endswith(PYBULLET_MESH_SUFFIXES)
            mesh = None
            if not readable or decompose:
                try:
                    mesh = trimesh.load(path, force="mesh")
                    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
                        raise ValueError("no triangles in it")
                except Exception as err:  # noqa: BLE001 - trimesh's readers raise many kinds
                    raise _fail(emb, f"mesh {written!r} of link {link.get('name')!r} cannot be read ({err}); "
                                     f"give the URDF {', '.join(PYBULLET_MESH_SUFFIXES)} meshes") from None
            stem = f"{link.get('name')}_{k}"
            if decompose and hull_stray_m(mesh) > HULL_STRAY_M:
                parts = [part for part in mesh.convex_decomposition(**LINK_VHACD_PARAMS) if len(part.faces) >= 4]
                if parts:
                    parts_dir.mkdir(exist_ok=True)
                    index = list(link).index(collision)
                    link.remove(collision)
                    for j, part in enumerate(parts):  # same origin and scale as the mesh they replace
                        part.export(parts_dir / f"{stem}_part{j}.obj", file_type="obj")
                        piece = ET.fromstring(ET.tostring(collision))
                        piece.find("geometry/mesh").set("filename", f"{PARTS_FOLDER}/{stem}_part{j}.obj")
                        link.insert(index + j, piece)
                    report["decomposed"][link.get("name")] = len(parts)
                    continue
            if not readable:
                parts_dir.mkdir(exist_ok=True)
                mesh.export(parts_dir / f"{stem}.obj", file_type="obj")
                mesh_el.set("filename", f"{PARTS_FOLDER}/{stem}.obj")
                report["converted"].append(written)
            else:
                mesh_el.set("filename", os.path.relpath(path, urdf_path.parent))
    out = urdf_path.with_name(urdf_path.stem + PHYSICS_URDF_SUFFIX)
    tree.write(out, encoding="unicode")
    return report


def check_loads(emb: Embodiment) -> dict:
    """The hand's physics URDF (built without decomposition, in a scratch copy; the user's
    files are untouched) loads into PyBullet. Returns write_physics_urdf's report."""
    with tempfile.TemporaryDirectory(prefix="coto-pybullet-") as tmp:
        copy = Path(tmp)
        for f in [emb.urdf_path, *mesh_files(emb.urdf_path)]:  # inside the folder: HandModel checked
            (copy / f.relative_to(emb.folder)).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(f, copy / f.relative_to(emb.folder))
        urdf = copy / emb.urdf_path.relative_to(emb.folder)
        report = write_physics_urdf(emb, urdf, decompose=False)
        client = p.connect(p.DIRECT)
        try:
            p.loadURDF(str(urdf.with_name(urdf.stem + PHYSICS_URDF_SUFFIX)), useFixedBase=True, physicsClientId=client)
        except p.error as err:
            raise _fail(emb, f"PyBullet (the physics check) cannot load {emb.spec.urdf}: {err}") from None
        finally:
            p.disconnect(client)
    return report
