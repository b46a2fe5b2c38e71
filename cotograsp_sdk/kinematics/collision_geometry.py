"""Collision geometry of a URDF, one trimesh per link in that link's frame.

pytorch_kinematics ignores <collision>, so the URDF is parsed with yourdfpy and the
meshes are built (primitives) or loaded (mesh files) here with trimesh.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np
import trimesh
import yourdfpy

from cotograsp_sdk.errors import CotoError
from cotograsp_sdk.io import atomic_write_text
from cotograsp_sdk.paths import cache_dir

#: Icosphere subdivisions for sphere primitives (2,562 vertices: facet error < 0.1 mm at r = 12 mm).
SPHERE_SUBDIVISIONS = 4
#: Facets around a cylinder primitive.
CYLINDER_SECTIONS = 48
#: Largest collision shape of a hand link (metres): the shipped palms are 0.10-0.11 m; a
#: forearm stub of a vendor URDF fits too. Larger is a unit mistake (millimetres).
MAX_LINK_EXTENT_M = 0.5


def parse_urdf(path: Path) -> yourdfpy.URDF:
    """The URDF's structure only (no meshes loaded; meshes are resolved by `resolve_mesh`),
    after checking that its links form one tree (`check_tree`)."""
    try:
        urdf = yourdfpy.URDF.load(
            str(path), build_scene_graph=False, load_meshes=False,
            build_collision_scene_graph=False, load_collision_meshes=False,
        )
    except Exception as err:  # noqa: BLE001 - yourdfpy raises many kinds
        raise CotoError(f"cannot parse URDF {path}: {err}") from err
    check_tree(path, urdf)
    return urdf


def check_tree(path: Path, urdf: yourdfpy.URDF) -> None:
    """A hand URDF is one tree: every joint joins two known links, no link has two parent
    joints, exactly one link (the root) has none, and following parents never loops."""
    links = {link.name for link in urdf.robot.links}
    parent: dict[str, str] = {}
    for j in urdf.robot.joints:
        for role, name in (("parent", j.parent), ("child", j.child)):
            if name not in links:
                raise CotoError(f"URDF {path}: joint {j.name!r} names {role} link {name!r}, which the URDF does not define")
        if j.child in parent:
            raise CotoError(f"URDF {path}: link {j.child!r} is the child of two joints; a hand URDF is one tree "
                            "(closed kinematic loops are not supported)")
        parent[j.child] = j.parent
    roots = sorted(links - set(parent))
    for start in parent:
        seen, link = {start}, start
        while link in parent:
            link = parent[link]
            if link in seen:
                raise CotoError(f"URDF {path}: the joints form a loop through link {link!r}; a hand URDF is one tree")
            seen.add(link)
    if len(roots) != 1:
        raise CotoError(f"URDF {path}: {len(roots)} links have no parent joint ({', '.join(roots[:5])}); a hand URDF "
                        "is one tree with one root link: attach the others with a fixed joint or remove them")


def resolve_mesh(urdf_path: Path, filename: str) -> Path:
    """Find a mesh file named in a URDF: relative to the URDF, or a package:// URI
    resolved by dropping leading path parts until the file is found next to the URDF."""
    name = filename
    for prefix in ("package://", "file://"):
        if name.startswith(prefix):
            name = name[len(prefix):]
    candidate = Path(name)
    if candidate.is_absolute() and candidate.is_file():
        return candidate.resolve()  # resolved (`..`, symlinks) so that callers' inside-the-folder tests hold
    parts = candidate.parts
    roots = [urdf_path.parent, *urdf_path.parent.parents][:4]
    for root in roots:
        for k in range(len(parts)):
            p = root.joinpath(*parts[k:])
            if p.is_file():
                return p.resolve()
    raise CotoError(f"mesh {filename!r} named in {urdf_path} not found next to the URDF (looked under {urdf_path.parent})")


#: A collision mesh whose convex hull lies within this of its surface (metres, 90th percentile of
#: hull-surface samples) is taken as its hull, as PyBullet takes it; a mesh whose hull strays
#: farther is truly concave and is decomposed for PyBullet. 5 mm is the contact distance: nearer
#: than that, the SDK and PyBullet agree on what touches (the Fourier hand's links: 1.0-2.7 mm).
HULL_STRAY_M = 0.005
#: Samples of a hull's surface for that test.
HULL_TEST_SAMPLES = 2000


def hull_stray_m(mesh: trimesh.Trimesh) -> float:
    """90th percentile distance (metres) from points on the mesh's convex hull to the mesh.

    Kept on disk by the mesh's content (cache/hull_stray/<sha256>), since every process
    that loads the hand asks again: 0.1-0.2 s per mesh, 1.6 s for the Fourier hand's 12."""
    h = hashlib.sha256(np.ascontiguousarray(mesh.vertices, dtype=np.float64).tobytes())
    h.update(np.ascontiguousarray(mesh.faces, dtype=np.int64).tobytes())
    h.update(f"{HULL_TEST_SAMPLES}".encode())
    path = cache_dir() / "hull_stray" / h.hexdigest()[:32]
    try:
        return float(path.read_text())
    except (OSError, ValueError):
        pass
    pts, _ = trimesh.sample.sample_surface(mesh.convex_hull, HULL_TEST_SAMPLES, seed=0)
    _, dist, _ = trimesh.proximity.closest_point(mesh, pts)
    stray = float(np.percentile(dist, 90))
    try:
        atomic_write_text(path, repr(stray))
    except CotoError:  # a read-only home still works, only slower
        pass
    return stray


def _origin(collision) -> np.ndarray:
    return np.asarray(collision.origin, dtype=float) if collision.origin is not None else np.eye(4)


def link_collision_meshes(urdf_path: Path, urdf: yourdfpy.URDF | None = None) -> dict[str, list[trimesh.Trimesh]]:
    """link name -> its collision shapes as meshes in the link frame (links without geometry omitted)."""
    urdf = urdf or parse_urdf(urdf_path)
    out: dict[str, list[trimesh.Trimesh]] = {}
    for link in urdf.robot.links:
        shapes = []
        for col in link.collisions:
            g = col.geometry
            if g.box is not None:
                m = trimesh.creation.box(extents=np.asarray(g.box.size, dtype=float))
            elif g.cylinder is not None:
                m = trimesh.creation.cylinder(radius=g.cylinder.radius, height=g.cylinder.length, sections=CYLINDER_SECTIONS)
            elif g.sphere is not None:
                m = trimesh.creation.icosphere(subdivisions=SPHERE_SUBDIVISIONS, radius=g.sphere.radius)
            elif g.mesh is not None:
                mesh_path = resolve_mesh(urdf_path, g.mesh.filename)
                try:
                    loaded = trimesh.load(mesh_path, force="mesh")
                except Exception as err:  # noqa: BLE001 - trimesh raises many kinds
                    raise CotoError(f"URDF {urdf_path}: link {link.name!r}: cannot read mesh {mesh_path}: {err}") from None
                if not isinstance(loaded, trimesh.Trimesh) or len(loaded.faces) == 0:
                    raise CotoError(f"URDF {urdf_path}: link {link.name!r}: mesh {mesh_path} has no faces")
                if g.mesh.scale is not None:
                    loaded.apply_scale(np.broadcast_to(np.asarray(g.mesh.scale, dtype=float), (3,)))
                # PyBullet collides with a mesh's convex hull. Where the hull stays on the
                # surface, the hull is the hand's surface here too (a hollow shell's inner walls
                # would otherwise give handprint points up to 13 mm inside what PyBullet
                # collides with: the Fourier palm); where it strays, the physics URDF gives
                # PyBullet the mesh's convex parts instead (embodiment/pybullet_meshes.py).
                m = loaded.convex_hull if hull_stray_m(loaded) <= HULL_STRAY_M else loaded
            else:
                continue
            m.apply_transform(_origin(col))
            _check_size(urdf_path, link.name, m)
            shapes.append(m)
        if shapes:
            out[link.name] = shapes
    return out


def _check_size(urdf_path: Path, link: str, m: trimesh.Trimesh) -> None:
    """Refuse link geometry in the wrong units before anything samples it (a palm in
    millimetres is 1000x too large: 10^6 x the surface samples)."""
    if not np.isfinite(m.vertices).all():
        raise CotoError(f"URDF {urdf_path}: link {link!r}: its collision geometry has NaN or infinite coordinates")
    extent = float(m.extents.max()) if len(m.vertices) else 0.0
    if extent > MAX_LINK_EXTENT_M:
        hint = " (millimetres? add scale=\"0.001 0.001 0.001\" to its <mesh>)" if extent > 50 * MAX_LINK_EXTENT_M else ""
        raise CotoError(f"URDF {urdf_path}: link {link!r} is {extent:.3g} m across; a hand link is at most "
                        f"{MAX_LINK_EXTENT_M} m (URDF lengths are metres){hint}")


def mesh_files(urdf_path: Path, urdf: yourdfpy.URDF | None = None) -> list[Path]:
    """Every mesh file the URDF's collision and visual elements name (for copying a hand)."""
    urdf = urdf or parse_urdf(urdf_path)
    files = set()
    for link in urdf.robot.links:
        for el in list(link.collisions) + list(link.visuals):
            if el.geometry is not None and el.geometry.mesh is not None:
                try:
                    files.add(resolve_mesh(urdf_path, el.geometry.mesh.filename))
                except CotoError:
                    if el in link.collisions:
                        raise
    return sorted(files)


def merge_link_shapes(shapes: list[trimesh.Trimesh]) -> trimesh.Trimesh:
    """One surface per link: the boolean union when the shapes are watertight (so no
    sample lies inside a neighbouring primitive), else their concatenation."""
    if len(shapes) == 1:
        return shapes[0]
    if all(s.is_watertight for s in shapes):
        try:
            return trimesh.boolean.union(shapes, engine="manifold")
        except Exception:  # noqa: BLE001 - fall back to plain concatenation
            pass
    return trimesh.util.concatenate(shapes)
