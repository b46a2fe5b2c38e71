"""Load a grasp object: a mesh (any format trimesh reads), a pybullet_data-style object URDF
(mesh + scale) or a point cloud (PLY/NPY/NPZ). Units are metres after `scale`.

The object is recentred on its bounding-box centre for the SDK's own use;
`T_original_centred` keeps the original frame so grasps can be reported in it.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import trimesh

from cotograsp_sdk.errors import CotoError

#: Largest extent a hand can grasp (metres): beyond it the units are probably wrong.
MAX_OBJECT_EXTENT_M = 0.5
#: Smallest extent worth grasping (metres): below it the units are probably wrong (e.g. km).
MIN_OBJECT_EXTENT_M = 0.005
#: Faces beyond which a mesh is decimated before use (keeps queries and VHACD bounded).
MAX_FACES = 200_000
#: Fewest points a point cloud must have to estimate a surface.
MIN_CLOUD_POINTS = 100
#: A mesh thinner than this fraction of its largest extent is degenerate (flat).
MIN_THICKNESS_RATIO = 1e-4
MESH_SUFFIXES = {".obj", ".stl", ".ply", ".off", ".glb", ".gltf"}
CLOUD_SUFFIXES = {".npy", ".npz"}


@dataclass
class GraspObject:
    """An object ready for the pipeline, in its centred frame (metres)."""

    path: Path
    scale: float
    mesh: trimesh.Trimesh | None  # None for point-cloud objects
    points: np.ndarray | None = None  # (P, 3) for point-cloud objects
    normals: np.ndarray | None = None  # (P, 3) unit outward
    T_original_centred: np.ndarray = field(default_factory=lambda: np.eye(4))

    @property
    def extents(self) -> np.ndarray:
        pts = self.mesh.vertices if self.mesh is not None else self.points
        return pts.max(0) - pts.min(0)

    def surface_samples(self, count: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
        """(count, 3) surface points and (count, 3) outward unit normals, centred frame."""
        if self.mesh is None:
            rng = np.random.default_rng(seed)
            idx = rng.choice(len(self.points), size=count, replace=len(self.points) < count)
            return self.points[idx], self.normals[idx]
        pts, face = trimesh.sample.sample_surface(self.mesh, count, seed=seed)
        return np.asarray(pts), self.mesh.face_normals[face]


def _fail(path: Path, msg: str) -> CotoError:
    return CotoError(f"object {path}: {msg}")


def _mesh_from_urdf(path: Path) -> tuple[Path, float]:
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as err:
        raise _fail(path, f"not a readable URDF: {err}") from None
    mesh_el = root.find(".//collision/geometry/mesh")
    if mesh_el is None:  # (an Element without children is falsy: compare with None)
        mesh_el = root.find(".//visual/geometry/mesh")
    if mesh_el is None:
        raise _fail(path, "the URDF has no <mesh> geometry; give the mesh file instead")
    mesh_path = (path.parent / mesh_el.get("filename", "")).resolve()
    scale = [float(s) for s in (mesh_el.get("scale") or "1 1 1").split()]
    if len(set(scale)) != 1:
        raise _fail(path, f"non-uniform mesh scale {scale} is not supported")
    return mesh_path, scale[0]


def _load_mesh(path: Path) -> trimesh.Trimesh:
    try:
        # process=False first: processing would silently drop NaN vertices.
        loaded = trimesh.load(path, force="mesh", process=False)
    except Exception as err:  # noqa: BLE001 - trimesh raises many kinds
        raise _fail(path, f"cannot read mesh: {err}") from None
    if not isinstance(loaded, trimesh.Trimesh) or len(loaded.faces) == 0:
        raise _fail(path, "the mesh is empty (no faces)")
    if not np.isfinite(loaded.vertices).all():
        raise _fail(path, "it has NaN or infinite coordinates")
    loaded.process(validate=True)
    return loaded


def _load_cloud(path: Path) -> tuple[np.ndarray, np.ndarray | None]:
    try:
        if path.suffix == ".npy":
            arr = np.load(path)
            pts, nrm = arr[:, :3], (arr[:, 3:6] if arr.shape[1] >= 6 else None)
        else:
            data = np.load(path)
            if "points" not in data:
                raise _fail(path, f"an NPZ cloud needs an array 'points' (N, 3) (and optional 'normals'); found {list(data)}")
            pts, nrm = data["points"], data["normals"] if "normals" in data else None
    except CotoError:
        raise
    except Exception as err:  # noqa: BLE001
        raise _fail(path, f"cannot read point cloud: {err}") from None
    if pts.ndim != 2 or pts.shape[1] != 3:
        raise _fail(path, f"expected points of shape (N, 3), got {pts.shape}")
    return pts.astype(np.float64), (nrm.astype(np.float64) if nrm is not None else None)


def _estimate_normals(points: np.ndarray, k: int = 16) -> np.ndarray:
    """PCA normals of the k nearest neighbours, oriented away from the centroid."""
    from scipy.spatial import cKDTree

    _, idx = cKDTree(points).query(points, k=min(k, len(points)))
    nb = points[idx] - points[idx].mean(1, keepdims=True)
    _, _, vt = np.linalg.svd(nb, full_matrices=False)
    n = vt[:, -1]
    flip = ((points - points.mean(0)) * n).sum(1) < 0
    n[flip] *= -1
    return n


def load_object(path: str | Path, scale: float | None = None, target_size_m: float | None = None,
                total_scale: float | None = None) -> GraspObject:
    """Load, scale, check and recentre an object.

    Args:
        scale: multiply the object by this (default 1), on top of an object URDF's own mesh scale.
        target_size_m: instead of `scale`, rescale so the largest extent is this size.
        total_scale: instead of both, the factor on the mesh file's own coordinates, URDF
            scale included: what `GraspObject.scale` and grasp files record, so a recorded
            object reloads at the size it was grasped at.
    """
    path = Path(path)
    for name, value in (("scale (--scale)", scale), ("target size (--size)", target_size_m), ("total scale", total_scale)):
        if value is not None and not (math.isfinite(value) and value > 0):
            raise _fail(path, f"{name} {value!r} is not valid: give a finite number > 0")
    if not path.exists():
        raise _fail(path, "file not found")
    suffix = path.suffix.lower()
    file_scale = 1.0
    src = path
    if suffix == ".urdf":
        src, file_scale = _mesh_from_urdf(path)
        if not src.exists():
            raise _fail(path, f"the mesh it names does not exist: {src}")
        suffix = src.suffix.lower()
    mesh, points, normals = None, None, None
    if suffix in CLOUD_SUFFIXES or (suffix == ".ply" and _ply_has_no_faces(src)):
        points, normals = _load_cloud(src) if suffix in CLOUD_SUFFIXES else _ply_points(src)
        coords = points
    elif suffix in MESH_SUFFIXES:
        mesh = _load_mesh(src)
        coords = mesh.vertices
    else:
        raise _fail(path, f"unknown format {path.suffix!r}; use a mesh ({', '.join(sorted(MESH_SUFFIXES))}), "
                    f"an object .urdf, or a point cloud (.ply, .npy, .npz)")
    if not np.isfinite(coords).all():
        raise _fail(path, "it has NaN or infinite coordinates")
    if points is not None and len(points) < MIN_CLOUD_POINTS:
        raise _fail(path, f"the point cloud has {len(points)} points; at least {MIN_CLOUD_POINTS} are needed")
    raw_extent = float((coords.max(0) - coords.min(0)).max())
    if raw_extent <= 0:
        raise _fail(path, "it is a single point (zero extent)")
    extents = coords.max(0) - coords.min(0)
    if extents.min() < MIN_THICKNESS_RATIO * raw_extent:
        raise _fail(path, f"it is flat (extents {np.round(extents, 6).tolist()}): a degenerate mesh has no volume to grasp")
    if total_scale is not None:
        s = total_scale
    elif target_size_m is not None:
        s = target_size_m / raw_extent
    else:
        s = (scale if scale is not None else 1.0) * file_scale
        size = raw_extent * s
        if not (MIN_OBJECT_EXTENT_M <= size <= MAX_OBJECT_EXTENT_M):
            suggestion = 0.1 / raw_extent
            raise _fail(path, f"its largest extent is {size:.4g} m after scale {s:g}, outside the graspable "
                        f"{MIN_OBJECT_EXTENT_M}..{MAX_OBJECT_EXTENT_M} m; wrong units? try --scale {suggestion:.3g} "
                        f"(gives 0.1 m), or --size 0.1 to rescale to a target size")
    centre = (coords.max(0) + coords.min(0)) / 2 * s
    T = np.eye(4)
    T[:3, 3] = centre  # centred -> original (scaled) frame
    if mesh is not None:
        mesh = mesh.copy()
        mesh.apply_scale(s)
        mesh.apply_translation(-centre)
        if len(mesh.faces) > MAX_FACES:
            mesh = _decimate(path, mesh)
    else:
        points = points * s - centre
        normals = normals if normals is not None else _estimate_normals(points)
        normals = normals / np.linalg.norm(normals, axis=1, keepdims=True).clip(1e-12)
    return GraspObject(path=path.resolve(), scale=s, mesh=mesh, points=points, normals=normals, T_original_centred=T)


def _ply_has_no_faces(path: Path) -> bool:
    try:
        with open(path, "rb") as f:
            header = f.read(2048).split(b"end_header")[0]
        return b"element face" not in header or b"element face 0" in header
    except OSError:
        return False


def _ply_points(path: Path) -> tuple[np.ndarray, np.ndarray | None]:
    cloud = trimesh.load(path)
    pts = np.asarray(cloud.vertices, dtype=np.float64)
    nrm = None
    normals = getattr(cloud, "vertex_normals", None) if isinstance(cloud, trimesh.Trimesh) else None
    if normals is not None and len(normals) == len(pts):
        nrm = np.asarray(normals)
    return pts, nrm


def _decimate(path: Path, mesh: trimesh.Trimesh) -> trimesh.Trimesh:
    try:
        return mesh.simplify_quadric_decimation(face_count=MAX_FACES)
    except Exception as err:  # noqa: BLE001 - the optional decimation backend is missing
        raise _fail(path, f"it has {len(mesh.faces):,} faces (more than {MAX_FACES:,}) and decimation failed ({err}); "
                    "simplify it first (e.g. with meshlab or `pip install fast-simplification`)") from None
