"""Geometry queries on an object, batched torch on the CPU (method.md 6, evaluation.md).

- signed distance: a precomputed grid, trilinear interpolation (differentiable in the
  query points); inside by the generalised winding number of the mesh (libigl; robust on
  meshes made of overlapping convex pieces and on open meshes), for point clouds by the
  normal of the nearest dense surface sample;
- nearest surface point and its outward normal; dense surface samples;
- convex hull, convexity c = V / V_hull (V from the SDF grid, so it is defined for
  non-watertight meshes); convex decomposition for the physics engine (the mesh's own
  closed convex pieces, else VHACD in process).
Everything is in the object's centred frame, metres. Preprocessing is cached on disk,
keyed by the file's content and the parameters.
"""

from __future__ import annotations

import copy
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

from cotograsp_sdk.io import atomic_write, cached_arrays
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
#: SDF grid nodes farther than this from the surface (metres) take the exact distance to the
#: mesh (point clouds: to every FAR_SUBSAMPLE-th dense sample, ~5 mm apart) instead of a
#: kd-tree query of all 100,000 samples, which cost 1-6 s per grid from far away. Within it
#: the grid is unchanged (checked on the 25 dev meshes); beyond it values differ by < 0.7 mm.
#: 2 cm: every grid node that trilinear interpolation reads for a point within the repulsion
#: margin (7 mm) plus a cell diagonal (<= 7 mm) is unchanged, so no energy term or check sees
#: a difference (1 cm is faster, 0.7 vs 1.2 s median, but not that).
FAR_QUERY_M = 0.02
FAR_SUBSAMPLE = 100
#: Grid nodes per facet test of the depth grid: a (chunk, facets) float32 matrix, 40 MB at
#: 2,000 facets (VHACD parts) and 500 MB at 25,000 (the hull of the dense samples of a convex
#: object, one part).
DEPTH_GRID_CHUNK = 5_000
#: Grid nodes this far outside the hull of the convex parts (metres) still get their depth
#: computed: float slack on the hull test, far below a grid cell.
HULL_TOLERANCE_M = 1e-6
#: penetration_depth looks up the points in grid cells with an inside node among their 8
#: corners, and in the cells this many cells around those: float slack on which cell a point
#: on a cell face falls in (a lookup reads only its own cell's corners).
PENETRABLE_CELL_DILATION = 1
#: kd-tree queries of at least this many points use every core (see _workers).
PARALLEL_QUERY_FROM = 10_000
#: Generalised winding number above which a point is inside a mesh (1 inside a closed
#: surface, 0 outside, fractional near holes; overlapping pieces add up past 1).
INSIDE_WINDING_NUMBER = 0.5
#: VHACD settings for the physics engine's convex parts (vhacdx's defaults: at most 64 parts,
#: 400k voxels): measured on 10 dev meshes in benchmarks/bench_libraries.py. 100k voxels is
#: 2.3x faster (mug 5.4 -> 2.3 s) with the mesh as close to the parts, but fewer grasps held
#: under strict on the iteration cells (docs/results.md), so it is not used.
VHACD_PARAMS = {"maxConvexHulls": 64, "resolution": 400_000}
#: Objects at least this convex (V / V_hull) collide as their hull, one part: VHACD cut the
#: convex toy cylinder into 64 parts (3.5 s) that stray inside the surface.
CONVEX_AS_HULL = 0.95
#: A mesh made of closed convex pieces collides as those pieces, exactly, instead of VHACD's
#: approximation of them (2-6 s): 21 of the 25 dev meshes are such (pybullet_data's random_urdfs
#: and its *_vhacd files are convex decompositions already). A piece counts as convex when its
#: volume is at least this share of its hull's (float slack; those pieces measure 1.0000).
CONVEX_PIECE = 0.999
#: 6: as 5 (5 was also, for two commits, SDF grids from the exact triangle distance, since
#: reverted; 6 keeps such grids from being served); 5: meshes of convex pieces collide as their
#: pieces (4: VHACD of them);
#: 4: SDF nodes over FAR_QUERY_M from the surface from the exact mesh distance (3: only
#: experiments with other FAR_QUERY_M); 2: SDF signs from the winding number (1: ray parity /
#: nearest normal); convex parts by VHACD in process (1: PyBullet's VHACD).
CACHE_VERSION = 6


def _workers(queries: int) -> int:
    """kd-tree query threads: all cores for big batches (the SDF grid); one for the small
    queries synthesis makes per candidate, where starting threads cost more than the query
    (0.8 s of a 5.4 s mug request went to thread start-up)."""
    return -1 if queries >= PARALLEL_QUERY_FROM else 1


def file_digest(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


@dataclass
class SDFGrid:
    values: Tensor  # (R, R, R) metres (signed distance, negative inside), indexed [x, y, z]; or
    #                 (C, R, R, R): C fields on the same nodes, read by one lookup
    origin: Tensor  # (3,) position of cell (0, 0, 0), metres
    spacing: float  # metres between grid nodes

    def query(self, points: Tensor) -> Tensor:
        """(P, 3) centred-frame points -> (P,) trilinear values, or (C, P) for C fields
        (differentiable in points)."""
        R = self.values.shape[-1]
        u = (points - self.origin) / (self.spacing * (R - 1)) * 2 - 1  # [-1, 1] per axis
        # grid_sample reads a (C, D, H, W) volume with grid coordinates ordered (W, H, D):
        # with the volume stored as [z, y, x], the coordinates are (x, y, z) as they are.
        fields = self.values if self.values.dim() == 4 else self.values[None]
        vol = fields.permute(0, 3, 2, 1)[None]
        out = torch.nn.functional.grid_sample(vol, u.view(1, 1, 1, -1, 3), mode="bilinear",
                                              padding_mode="border", align_corners=True)
        return out.view(len(fields), -1) if self.values.dim() == 4 else out.view(-1)


def _facet_planes(vertices: np.ndarray) -> np.ndarray | None:
    """(F, 4) outward facet planes [n, offset] of the hull of `vertices`, or None for a part
    with no volume (VHACD emits flat slivers: all points in one plane, which Qhull refuses)."""
    if len(vertices) < 4:
        return None
    try:
        return ConvexHull(vertices).equations
    except QhullError:
        return None


def _convex_pieces(mesh: trimesh.Trimesh) -> list[trimesh.Trimesh]:
    """The mesh's connected pieces when every one is closed and convex (CONVEX_PIECE) and there
    are at most as many as VHACD would make; else [] (VHACD decides the parts)."""
    pieces = mesh.split(only_watertight=False, repair=False)  # repair would close an open piece's holes
    if not pieces or len(pieces) > VHACD_PARAMS["maxConvexHulls"]:
        return []
    for piece in pieces:
        if not piece.is_watertight:
            return []
        try:
            hull_volume = ConvexHull(piece.vertices).volume
        except QhullError:  # flat: no volume
            return []
        if abs(piece.volume) < CONVEX_PIECE * hull_volume:
            return []
    return pieces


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
        self._on: dict[torch.device, ObjectGeometry] = {}  # on(): copies for other devices
        self.sdf = self._load_or_build_sdf()

    # -- cache ---------------------------------------------------------------------
    def _cache_folder(self) -> Path:
        key = json.dumps({"file": file_digest(self.obj.path), "scale": self.obj.scale, "res": self.resolution,
                          "pad": SDF_PADDING_M, "vhacd": VHACD_PARAMS, "v": CACHE_VERSION}, sort_keys=True)
        return cache_dir() / "objects" / hashlib.sha256(key.encode()).hexdigest()[:16]

    def _cached_arrays(self, name: str, build) -> dict[str, np.ndarray]:
        """Arrays stored as `name`.npz in this object's cache folder; build() -> dict makes them
        on a miss (and when uncached)."""
        return cached_arrays(self.cache_path / f"{name}.npz" if self.cache_path else None, build)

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
        values = self.signed_distance_without_grid(nodes)
        return SDFGrid(torch.tensor(values.reshape((self.resolution,) * 3), dtype=torch.float32),
                       torch.tensor(lo, dtype=torch.float32), spacing)

    def signed_distance_without_grid(self, points: np.ndarray) -> np.ndarray:
        """(P, 3) centred-frame points -> (P,) signed distance (metres, negative inside), no grid:
        point-to-plane near the nearest dense sample, point-to-sample farther (_nearest_along);
        sign from the winding number (meshes) or the nearest sample's normal (point clouds).
        (The exact triangle distance, libigl, is 4x faster on a grid's nodes but moved Shadow's
        strict holds down on the dev cells: docs/results.md, "Object preprocessing".)"""
        pts = np.ascontiguousarray(points, dtype=np.float64)
        dist, along = self._nearest_along(pts)
        mesh = self.obj.mesh
        if mesh is not None and self.inside_test == "winding":
            import igl

            # Outside the mesh's bounding box nothing is inside it: most of a grid's nodes (its
            # padding) skip the winding number, 0.3 of the 0.9 s a dev mesh's grid took.
            boxed = np.all((pts >= mesh.bounds[0]) & (pts <= mesh.bounds[1]), axis=1)
            inside = np.zeros(len(pts), dtype=bool)
            inside[boxed] = igl.fast_winding_number(np.asarray(mesh.vertices, dtype=np.float64),
                                                    np.asarray(mesh.faces, dtype=np.int64),
                                                    pts[boxed]) > INSIDE_WINDING_NUMBER
        elif mesh is not None and mesh.is_watertight:
            inside = mesh.contains(pts)
        else:
            inside = along < 0
        return np.where(inside, -dist, dist)

    def _nearest_along(self, pts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Distance to the dense samples (point-to-plane within PLANE_DISTANCE_SPACINGS of the
        nearest) and the offset along its normal, for points within FAR_QUERY_M of the surface.
        Farther points (where a kd-tree query of the dense samples is slow) take the exact
        distance to the mesh's triangles (libigl), or for a point cloud the distance to every
        FAR_SUBSAMPLE-th sample; `along` is their offset along that nearest sample's normal."""
        # The coarse samples first: a point farther from them than FAR_QUERY_M plus their
        # covering radius (the farthest any dense sample lies from a coarse one) is farther than
        # FAR_QUERY_M from every dense sample, so the bounded query below would find nothing for
        # it. Leaving those out of it gives the same values and spares it 3/4 of a grid's nodes.
        coarse_tree, cover = self._coarse_samples
        d_coarse, j = coarse_tree.query(pts, workers=_workers(len(pts)))
        d, i = np.full(len(pts), np.inf), np.zeros(len(pts), dtype=np.int64)
        maybe = d_coarse <= FAR_QUERY_M + cover
        d[maybe], i[maybe] = self._tree.query(pts[maybe], workers=_workers(int(maybe.sum())),
                                              distance_upper_bound=FAR_QUERY_M)
        far = ~np.isfinite(d)
        if far.any():
            i[far] = j[far] * FAR_SUBSAMPLE
            d_far = d_coarse[far]
            mesh = self.obj.mesh
            if mesh is not None:
                import igl

                d_far = np.sqrt(igl.point_mesh_squared_distance(pts[far], np.asarray(mesh.vertices, dtype=np.float64),
                                                                np.asarray(mesh.faces, dtype=np.int64))[0])
            d[far] = d_far
        along = ((pts - self.samples[i]) * self.sample_normals[i]).sum(1)
        near = d < PLANE_DISTANCE_SPACINGS * self.sample_spacing_m
        return np.where(near, np.abs(along), d), along

    @cached_property
    def _coarse_samples(self) -> tuple[cKDTree, float]:
        """A kd-tree of every FAR_SUBSAMPLE-th dense sample and its covering radius (metres: the
        farthest any dense sample lies from its nearest coarse one)."""
        tree = cKDTree(self.samples[::FAR_SUBSAMPLE])
        return tree, float(tree.query(self.samples, workers=_workers(len(self.samples)))[0].max())

    def on(self, device: torch.device | str) -> "ObjectGeometry":
        """This geometry with the grids the optimiser reads on `device`, made once per device;
        on the grids' own device, itself."""
        device = torch.device(device)
        if device == self.sdf.values.device:
            return self
        if device not in self._on:
            self._on[device] = self.copy_on(device)
        return self._on[device]

    def copy_on(self, device: torch.device) -> "ObjectGeometry":
        """A copy whose grids the optimiser reads (the SDF, the physics depth and the penetrable
        cells) are on `device`; kd-trees, meshes and samples stay shared, on the CPU."""
        from cotograsp_sdk.device import on_device

        other = copy.copy(self)
        other.sdf = on_device(self.sdf, device)
        other.__dict__["physics_depth_grid"] = on_device(self.physics_depth_grid, device)
        other.__dict__["_sdf_and_depth"] = on_device(self._sdf_and_depth, device)
        other.__dict__["_penetrable_cells"] = self._penetrable_cells.to(device)
        other._on = {}
        return other

    # -- queries ---------------------------------------------------------------------
    def signed_distance(self, points: Tensor) -> Tensor:
        """(..., 3) centred-frame points (metres) -> (...) signed distance, negative inside;
        differentiable in `points` (trilinear in the SDF grid)."""
        return self.sdf.query(points.reshape(-1, 3).float()).view(points.shape[:-1])

    def signed_distance_and_physics_depth(self, points: Tensor) -> tuple[Tensor, Tensor]:
        """(..., 3) centred-frame points -> their signed distance and physics_depth_grid depth
        (...) each, metres, from one lookup of both grids (the optimiser's E_pen reads both at
        every point, every step); the same values as the two queries apart."""
        both = self._sdf_and_depth.query(points.reshape(-1, 3).float())
        return both[0].view(points.shape[:-1]), both[1].view(points.shape[:-1])

    @cached_property
    def _sdf_and_depth(self) -> SDFGrid:
        return SDFGrid(torch.stack([self.sdf.values, self.physics_depth_grid.values]), self.sdf.origin, self.sdf.spacing)

    def penetration_depth(self, points: Tensor) -> Tensor:
        """(..., 3) centred-frame points -> (...) how deep each lies inside the object (metres, 0
        outside): inside the mesh (-SDF) or inside the convex parts PyBullet collides with,
        whichever is deeper (the optimiser's E_pen). Differentiable in `points`. Only the points
        in _penetrable_cells are looked up: elsewhere every grid node a lookup would read is
        outside both, so the depth is exactly 0 with a zero gradient, as the lookup would give.
        Most of a hand's surface is there (82 % of it in the mug's optimiser batches; the box
        around the object's inside nodes that this replaced looked up twice as many points)."""
        return self.penetration_depth_of_coordinates(points.movedim(-1, 0))

    def penetration_depth_of_coordinates(self, xyz: Tensor) -> Tensor:
        """penetration_depth of points given coordinate-major: xyz (3, ...) -> (...) metres."""
        cells = self._penetrable_cells
        R = cells.shape[0]
        # Per axis, the cell index: 3x faster than arithmetic on (..., 3) with a broadcast (3,).
        # Clamped, floored and combined in floats, in place, with one conversion to long at the
        # end: half the time of converting each axis (10.9 -> 5.6 ms for 192 x 4784 points), the
        # same cells. Floats hold the flat index exactly below 2^24 cells; finer grids use doubles.
        exact = xyz.detach() if R ** 3 < 2 ** 24 else xyz.detach().double()
        x, y, z = ((exact[a] - self.sdf.origin[a]).div_(self.sdf.spacing).clamp_(0, R - 1).floor_() for a in range(3))
        # One flat lookup: indexing with three index tensors cost 8x as long (57k points).
        near = cells.view(-1).take(x.mul_(R).add_(y).mul_(R).add_(z).long())
        sdf, depth = self.signed_distance_and_physics_depth(xyz[:, near].T)
        return torch.zeros(xyz.shape[1:], dtype=sdf.dtype, device=xyz.device).masked_scatter(
            near, torch.maximum(torch.relu(-sdf), depth))

    @cached_property
    def _penetrable_cells(self) -> Tensor:
        """(R - 1, R - 1, R - 1) bool over the grid's cells [x, y, z]: the cell has a node inside
        the mesh or the convex parts (SDF <= 0 or depth > 0) among its 8 corners, or lies within
        PENETRABLE_CELL_DILATION cells of one that has. A point in any other cell (points off
        the grid read its border cells) has none of those nodes among the 8 a lookup reads."""
        sdf, depth = self._sdf_and_depth.values
        inside = ((sdf <= 0) | (depth > 0)).float()[None, None]  # (1, 1, R, R, R) nodes
        corners = torch.nn.functional.max_pool3d(inside, kernel_size=2, stride=1)  # (.., R-1, R-1, R-1) cells
        k = 2 * PENETRABLE_CELL_DILATION + 1
        return torch.nn.functional.max_pool3d(corners, kernel_size=k, stride=1, padding=PENETRABLE_CELL_DILATION)[0, 0] > 0

    def signed_distance_and_gradient(self, points: Tensor) -> tuple[Tensor, Tensor]:
        p = points.detach().clone().requires_grad_(True)
        d = self.signed_distance(p)
        (g,) = torch.autograd.grad(d.sum(), p)
        return d.detach(), g

    def nearest_surface(self, points: Tensor) -> tuple[Tensor, Tensor, Tensor]:
        """(P, 3) -> nearest dense surface sample (P, 3), its outward normal (P, 3), distance (P,)."""
        d, i = self._tree.query(points.detach().cpu().numpy().astype(np.float64), workers=_workers(len(points)))
        return (torch.tensor(self.samples[i], dtype=torch.float32), torch.tensor(self.sample_normals[i], dtype=torch.float32),
                torch.tensor(d, dtype=torch.float32))

    def surface_distance(self, points: Tensor, within_m: float) -> Tensor:
        """(P, 3) centred-frame points -> (P,) distance to the nearest dense surface sample
        (metres), exact up to `within_m` and +inf beyond: a bounded kd-tree query, much faster
        than nearest_surface for a handprint whose points are mostly far away (recognition took
        half the time on the iteration cells)."""
        d, _ = self._tree.query(points.detach().cpu().numpy().astype(np.float64), workers=_workers(len(points)),
                                distance_upper_bound=within_m)
        return torch.tensor(d, dtype=torch.float32)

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
        """An OBJ of convex parts, one `o` group per part as PyBullet reads them, cached next to
        the SDF: the hull of a convex object (CONVEX_AS_HULL), the mesh's own pieces when they
        are closed and convex (CONVEX_PIECE), else VHACD in process (trimesh and vhacdx), which
        on the dev meshes strays far less from the mesh than PyBullet's own VHACD, which filled
        the mug's cavity (benchmarks/results/libraries.json)."""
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
            parts = _convex_pieces(mesh) or [
                part for part in mesh.convex_decomposition(**VHACD_PARAMS) if _facet_planes(part.vertices) is not None]
        if not parts:  # convex enough, or VHACD found nothing usable: the hull is the one part
            parts = [self.hull]
        scene = trimesh.Scene({f"part_{i}": part for i, part in enumerate(parts)})
        atomic_write(out, lambda tmp: scene.export(tmp, file_type="obj"))
        return out

    @cached_property
    def _convex_parts(self) -> list[tuple[np.ndarray, np.ndarray]]:
        """Per convex part of convex_decomposition() with a volume: its vertices (V, 3) and its
        (F, 4) outward facet planes [n, offset]."""
        parts = trimesh.load(self.convex_decomposition(), force="mesh", process=False).split(only_watertight=False)
        out = [(np.asarray(part.vertices), _facet_planes(part.vertices)) for part in parts]
        return [(v, pl) for v, pl in out if pl is not None]

    @cached_property
    def _convex_part_planes(self) -> list[np.ndarray]:
        """Per convex part: (F, 4) outward facet planes [n, offset]."""
        return [pl for _, pl in self._convex_parts]

    @cached_property
    def _convex_parts_torch(self) -> tuple[Tensor, Tensor]:
        """All facet planes stacked (F_total, 4) and the part index of each (F_total,)."""
        planes = self._convex_part_planes
        if not planes:
            return torch.zeros(0, 4), torch.zeros(0, dtype=torch.long)
        return (torch.tensor(np.concatenate(planes), dtype=torch.float32),
                torch.cat([torch.full((len(p),), i, dtype=torch.long) for i, p in enumerate(planes)]))

    @cached_property
    def _parts_hull(self) -> Tensor | None:
        """(F, 4) facet planes of the hull of every convex part's vertices (None for one part,
        which is its own hull): no part can contain a point outside it."""
        parts = self._convex_parts
        hull = _facet_planes(np.concatenate([v for v, _ in parts])) if len(parts) > 1 else None
        return torch.tensor(hull, dtype=torch.float32) if hull is not None else None

    def physics_penetration(self, points: Tensor) -> Tensor:
        """(..., 3) object-frame points -> depth (...) metres inside the convex parts the physics
        engine collides with (0 outside); differentiable. Differs from the mesh SDF where the
        decomposition fills cavities (a mug's inside) or rounds concave corners."""
        planes, part = self._convex_parts_torch
        flat = points.reshape(-1, 3)
        if len(planes) == 0:
            return torch.zeros(points.shape[:-1])
        # Only points inside the parts' hull (a few of a grasp's 2,048 hand points, a fraction of
        # the depth grid's nodes) are tested against every facet: the same values, 3-50x faster.
        hull = self._parts_hull
        if hull is None:
            idx = torch.arange(len(flat))
        else:
            with torch.no_grad():
                idx = torch.nonzero(torch.cat([((c @ hull[:, :3].T + hull[:, 3]) <= HULL_TOLERANCE_M).all(1)
                                               for c in flat.split(DEPTH_GRID_CHUNK)])).squeeze(1)
        depth = torch.zeros(len(flat), dtype=flat.dtype)
        if len(idx):
            d = flat[idx] @ planes[:, :3].T + planes[:, 3]  # (P, F_total) signed distance to each facet plane
            n_parts = int(part.max()) + 1
            worst = torch.full((len(idx), n_parts), -float("inf")).scatter_reduce(
                1, part.expand(len(idx), -1), d, reduce="amax")  # (P, parts): inside a part iff < 0
            depth = depth.index_put((idx,), torch.relu(-worst).amax(1))
        return depth.view(points.shape[:-1])

    @cached_property
    def physics_depth_grid(self) -> SDFGrid:
        """physics_penetration() baked on the SDF's grid nodes (0 outside, depth inside), cached:
        a grid lookup per optimiser step instead of a test against every facet (100x faster)."""
        def build() -> dict[str, np.ndarray]:
            R = self.resolution
            axes = [self.sdf.origin[i] + self.sdf.spacing * torch.arange(R) for i in range(3)]
            nodes = torch.stack(torch.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 3)
            with torch.no_grad():
                values = torch.cat([self.physics_penetration(c) for c in nodes.split(DEPTH_GRID_CHUNK)])
            return {"values": values.view(R, R, R).numpy()}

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
