"""Geometry queries on an object, batched torch on the CPU (method.md 6, evaluation.md).

- signed distance: a precomputed grid, trilinear interpolation (differentiable in the
  query points); inside by the generalised winding number of the mesh (libigl; robust on
  meshes made of overlapping convex pieces and on open meshes), for point clouds by the
  normal of the nearest dense surface sample;
- nearest surface point and its outward normal; dense surface samples;
- convex hull, convexity c = V / V_hull (V from the SDF grid, so it is defined for
  non-watertight meshes); convex decomposition for the physics engine (VHACD in process).
Everything is in the object's centred frame, metres. Preprocessing is cached on disk,
keyed by the file's content and the parameters.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np
import torch
import trimesh
from scipy.spatial import ConvexHull, QhullError, cKDTree
from torch import Tensor

from cotograsp_sdk.io import atomic_write
from cotograsp_sdk.objects.loading import GraspObject
from cotograsp_sdk.paths import cache_dir

#: SDF grid cells per axis (64: ~2 mm cells on a 10 cm object with its padding).
SDF_RESOLUTION = 64
#: Free space kept around the object in the grid (metres): hand points up to this far
#: outside still get a true distance; beyond it the distance is clamped at the border.
SDF_PADDING_M = 0.03
#: Dense surface samples behind the distance queries (~0.5 mm spacing on a 10 cm object).
DENSE_SURFACE_SAMPLES = 100_000
#: Within this many sample spacings of the nearest sample, distance is point-to-plane.
PLANE_DISTANCE_SPACINGS = 2.0
#: Generalised winding number above which a point is inside a mesh (1 inside a closed
#: surface, 0 outside, fractional near holes; overlapping pieces add up past 1).
INSIDE_WINDING_NUMBER = 0.5
#: VHACD settings for the physics engine's convex parts (vhacdx's defaults: at most 64 parts,
#: 400k voxels): measured on 10 dev meshes in benchmarks/bench_libraries.py.
VHACD_PARAMS = {"maxConvexHulls": 64, "resolution": 400_000}
#: Objects at least this convex (V / V_hull) collide as their hull, one part: VHACD cut the
#: convex toy cylinder into 64 parts (3.5 s) that stray inside the surface.
CONVEX_AS_HULL = 0.95
#: 2: SDF signs from the winding number (1: ray parity / nearest normal); convex parts by
#: VHACD in process (1: PyBullet's VHACD).
CACHE_VERSION = 2


def file_digest(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


@dataclass
class SDFGrid:
    values: Tensor  # (R, R, R) signed distance in metres, indexed [x, y, z], negative inside
    origin: Tensor  # (3,) position of cell (0, 0, 0), metres
    spacing: float  # metres between grid nodes

    def query(self, points: Tensor) -> Tensor:
        """(P, 3) centred-frame points -> (P,) signed distance (differentiable in points)."""
        R = self.values.shape[0]
        u = (points - self.origin) / (self.spacing * (R - 1)) * 2 - 1  # [-1, 1] per axis
        # grid_sample reads a (D, H, W) volume with grid coordinates ordered (W, H, D):
        # with the volume stored as [z, y, x], the coordinates are (x, y, z) as they are.
        vol = self.values.permute(2, 1, 0)[None, None]
        out = torch.nn.functional.grid_sample(vol, u.view(1, 1, 1, -1, 3), mode="bilinear",
                                              padding_mode="border", align_corners=True)
        return out.view(-1)


def _facet_planes(vertices: np.ndarray) -> np.ndarray | None:
    """(F, 4) outward facet planes [n, offset] of the hull of `vertices`, or None for a part
    with no volume (VHACD emits flat slivers: all points in one plane, which Qhull refuses)."""
    if len(vertices) < 4:
        return None
    try:
        return ConvexHull(vertices).equations
    except QhullError:
        return None


class ObjectGeometry:
    """Queries on one loaded object; build with `ObjectGeometry(obj)` (cached on disk)."""

    def __init__(self, obj: GraspObject, resolution: int = SDF_RESOLUTION, use_cache: bool = True,
                 inside_test: str = "winding"):
        """inside_test: "winding" (the default) or "parity", the ray-parity/nearest-normal test the
        SDK used before (kept so benchmarks/bench_libraries.py can measure the two; never cached)."""
        self.obj = obj
        self.resolution = resolution
        self.inside_test = inside_test
        if inside_test != "winding":
            use_cache = False
        pts, nrm = obj.surface_samples(DENSE_SURFACE_SAMPLES, seed=0)
        self.samples = pts.astype(np.float64)
        self.sample_normals = nrm.astype(np.float64)
        self._tree = cKDTree(self.samples)
        area = obj.mesh.area if obj.mesh is not None else None
        self.sample_spacing_m = float(np.sqrt(area / len(pts))) if area else float(
            np.median(self._tree.query(self.samples[:2000], k=2)[0][:, 1]))
        self.cache_path = self._cache_folder() if use_cache else None
        self._scratch: Path | None = None  # convex_decomposition()'s folder when uncached
        self.sdf = self._load_or_build_sdf()

    # -- cache ---------------------------------------------------------------------
    def _cache_folder(self) -> Path:
        key = json.dumps({"file": file_digest(self.obj.path), "scale": self.obj.scale, "res": self.resolution,
                          "pad": SDF_PADDING_M, "v": CACHE_VERSION}, sort_keys=True)
        return cache_dir() / "objects" / hashlib.sha256(key.encode()).hexdigest()[:16]

    def _cached_arrays(self, name: str, build) -> dict[str, np.ndarray]:
        """Arrays stored as `name`.npz in this object's cache folder; build() -> dict makes them
        on a miss (and when uncached)."""
        path = self.cache_path / f"{name}.npz" if self.cache_path else None
        if path is not None and path.is_file():
            with np.load(path) as d:
                return {k: d[k] for k in d.files}
        arrays = build()
        if path is not None:
            def write(tmp: str) -> None:
                with open(tmp, "wb") as f:
                    np.savez(f, **arrays)
            atomic_write(path, write)
        return arrays

    def _load_or_build_sdf(self) -> SDFGrid:
        def build() -> dict[str, np.ndarray]:
            grid = self._build_sdf()
            return {"values": grid.values.numpy(), "origin": grid.origin.numpy(), "spacing": np.asarray(grid.spacing)}

        d = self._cached_arrays("sdf", build)
        return SDFGrid(torch.from_numpy(d["values"]), torch.from_numpy(d["origin"]), float(d["spacing"]))

    def _build_sdf(self) -> SDFGrid:
        lo = self.samples.min(0) - SDF_PADDING_M
        hi = self.samples.max(0) + SDF_PADDING_M
        spacing = float((hi - lo).max() / (self.resolution - 1))
        axes = [lo[i] + spacing * np.arange(self.resolution) for i in range(3)]
        nodes = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 3)
        values = self.signed_distance_exact_ish(nodes)
        return SDFGrid(torch.tensor(values.reshape((self.resolution,) * 3), dtype=torch.float32),
                       torch.tensor(lo, dtype=torch.float32), spacing)

    def signed_distance_exact_ish(self, points: np.ndarray) -> np.ndarray:
        """Signed distance from the dense samples (no grid): point-to-plane near the surface,
        point-to-sample farther; sign from the winding number (meshes) or the nearest normal."""
        d, i = self._tree.query(points, workers=-1)
        diff = points - self.samples[i]
        along = (diff * self.sample_normals[i]).sum(1)
        near = d < PLANE_DISTANCE_SPACINGS * self.sample_spacing_m
        dist = np.where(near, np.abs(along), d)
        mesh = self.obj.mesh
        if mesh is not None and self.inside_test == "winding":
            import igl

            w = igl.fast_winding_number(np.asarray(mesh.vertices, dtype=np.float64),
                                        np.asarray(mesh.faces, dtype=np.int64), np.ascontiguousarray(points, dtype=np.float64))
            inside = w > INSIDE_WINDING_NUMBER
        elif mesh is not None and mesh.is_watertight:
            inside = mesh.contains(points)
        else:
            inside = along < 0
        return np.where(inside, -dist, dist)

    # -- queries ---------------------------------------------------------------------
    def signed_distance(self, points: Tensor) -> Tensor:
        """(..., 3) centred-frame points (metres) -> (...) signed distance, negative inside;
        differentiable in `points` (trilinear in the SDF grid)."""
        return self.sdf.query(points.reshape(-1, 3).float()).view(points.shape[:-1])

    def signed_distance_and_gradient(self, points: Tensor) -> tuple[Tensor, Tensor]:
        p = points.detach().clone().requires_grad_(True)
        d = self.signed_distance(p)
        (g,) = torch.autograd.grad(d.sum(), p)
        return d.detach(), g

    def nearest_surface(self, points: Tensor) -> tuple[Tensor, Tensor, Tensor]:
        """(P, 3) -> nearest dense surface sample (P, 3), its outward normal (P, 3), distance (P,)."""
        d, i = self._tree.query(points.detach().cpu().numpy().astype(np.float64), workers=-1)
        return (torch.tensor(self.samples[i], dtype=torch.float32), torch.tensor(self.sample_normals[i], dtype=torch.float32),
                torch.tensor(d, dtype=torch.float32))

    def surface_samples(self, count: int, seed: int = 0) -> tuple[Tensor, Tensor]:
        """(count, 3) points and outward normals, drawn from the dense samples."""
        idx = np.random.default_rng(seed).choice(len(self.samples), size=count, replace=count > len(self.samples))
        return torch.tensor(self.samples[idx], dtype=torch.float32), torch.tensor(self.sample_normals[idx], dtype=torch.float32)

    @cached_property
    def hull(self) -> trimesh.Trimesh:
        h = ConvexHull(self.samples)
        return trimesh.Trimesh(self.samples[h.vertices], np.searchsorted(h.vertices, h.simplices), process=True).convex_hull

    @cached_property
    def volume_m3(self) -> float:
        """Volume inside the surface, counted on the SDF grid."""
        return float((self.sdf.values < 0).sum()) * self.sdf.spacing ** 3

    @property
    def convexity(self) -> float:
        """c = V / V_hull in [0, 1]: 1 for convex objects, small for mugs, tori, plates with holes."""
        return float(min(1.0, self.volume_m3 / self.hull.volume)) if self.hull.volume > 0 else 0.0

    def convex_decomposition(self) -> Path:
        """An OBJ of convex parts (VHACD in process, through trimesh and vhacdx), one `o` group
        per part as PyBullet reads them, cached next to the SDF. On the dev meshes it strays
        far less from the mesh than PyBullet's own VHACD, which filled the mug's cavity
        (benchmarks/results/libraries.json)."""
        if self.cache_path is None and self._scratch is None:
            import tempfile  # uncached: a folder of this object's own (a shared one served stale parts)

            self._scratch = Path(tempfile.mkdtemp(prefix="coto-vhacd-"))
        folder = self.cache_path or self._scratch
        out = folder / "vhacd.obj"
        if out.is_file():
            return out
        mesh = self.obj.mesh if self.obj.mesh is not None else self.hull
        parts = []
        if self.convexity < CONVEX_AS_HULL:
            parts = [part for part in mesh.convex_decomposition(**VHACD_PARAMS) if _facet_planes(part.vertices) is not None]
        if not parts:  # convex enough, or VHACD found nothing usable: the hull is the one part
            parts = [self.hull]
        scene = trimesh.Scene({f"part_{i}": part for i, part in enumerate(parts)})
        atomic_write(out, lambda tmp: scene.export(tmp, file_type="obj"))
        return out

    @cached_property
    def _convex_part_planes(self) -> list[np.ndarray]:
        """Per convex part of convex_decomposition(): (F, 4) outward facet planes [n, offset]."""
        parts = trimesh.load(self.convex_decomposition(), force="mesh", process=False).split(only_watertight=False)
        planes = [_facet_planes(part.vertices) for part in parts]
        return [p for p in planes if p is not None]

    @cached_property
    def _convex_parts_torch(self) -> tuple[Tensor, Tensor]:
        """All facet planes stacked (F_total, 4) and the part index of each (F_total,)."""
        planes = self._convex_part_planes
        if not planes:
            return torch.zeros(0, 4), torch.zeros(0, dtype=torch.long)
        return (torch.tensor(np.concatenate(planes), dtype=torch.float32),
                torch.cat([torch.full((len(p),), i, dtype=torch.long) for i, p in enumerate(planes)]))

    def physics_penetration(self, points: Tensor) -> Tensor:
        """(..., 3) object-frame points -> depth (...) metres inside the convex parts the physics
        engine collides with (0 outside); differentiable. Differs from the mesh SDF where the
        decomposition fills cavities (a mug's inside) or rounds concave corners."""
        planes, part = self._convex_parts_torch
        flat = points.reshape(-1, 3)
        if len(planes) == 0:
            return torch.zeros(points.shape[:-1])
        d = flat @ planes[:, :3].T + planes[:, 3]  # (P, F_total) signed distance to each facet plane
        n_parts = int(part.max()) + 1
        worst = torch.full((len(flat), n_parts), -float("inf")).scatter_reduce(
            1, part.expand(len(flat), -1), d, reduce="amax")  # (P, parts): inside a part iff < 0
        return torch.relu(-worst).amax(1).view(points.shape[:-1])

    @cached_property
    def physics_depth_grid(self) -> SDFGrid:
        """physics_penetration() baked on the SDF's grid nodes (0 outside, depth inside), cached:
        a grid lookup per optimiser step instead of a test against every facet (100x faster)."""
        def build() -> dict[str, np.ndarray]:
            R = self.resolution
            axes = [self.sdf.origin[i] + self.sdf.spacing * torch.arange(R) for i in range(3)]
            nodes = torch.stack(torch.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 3)
            with torch.no_grad():
                values = torch.cat([self.physics_penetration(c) for c in nodes.split(20_000)]).view(R, R, R)
            return {"values": values.numpy()}

        return SDFGrid(torch.from_numpy(self._cached_arrays("physics_depth", build)["values"]), self.sdf.origin,
                       self.sdf.spacing)

    def info(self) -> dict:
        return {
            "path": str(self.obj.path), "scale": self.obj.scale,
            "extents_m": [round(float(e), 5) for e in self.obj.extents],
            "watertight": bool(self.obj.mesh.is_watertight) if self.obj.mesh is not None else None,
            "faces": int(len(self.obj.mesh.faces)) if self.obj.mesh is not None else None,
            "points": None if self.obj.mesh is not None else int(len(self.obj.points)),
            "convexity": round(self.convexity, 4), "volume_cm3": round(self.volume_m3 * 1e6, 3),
            "hull_volume_cm3": round(float(self.hull.volume) * 1e6, 3),
            "sdf_grid": [self.resolution] * 3, "sdf_spacing_mm": round(self.sdf.spacing * 1e3, 3),
            "cache_path": str(self.cache_path) if self.cache_path else None,
        }
