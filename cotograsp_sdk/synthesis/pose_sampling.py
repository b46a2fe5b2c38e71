"""Topology-conditioned pose sampling (seed section E). Every number comes from the hand's YAML.

Returns T_palm_object: the object's centred frame -> the palm frame (4x4).

- Topologies with a palm zone: a random point on the object's convex hull; the centre of the
  topology's own palm zones' handprint points is put there, PALM_STANDOFF_M out along the
  hull normal, the palm direction along the inward hull normal (the palm flat on the hull
  there), with a random roll about that axis.
- Palm-free topologies: the object's centre goes to a random voxel of the template's own
  sub-workspace (its zones' handprint points over random configurations), truncated by the
  workspace radius around the hand's workspace centre, a half-space in front of the palm,
  and a minimum height; the object must clear the straight-pose palm by palm_clearance_m.
- Opposition poses (palm-free topologies whose zones lie on two or more hand parts, e.g. M3:
  index and thumb; the `opposition_poses` option): one of the sub-workspace's configurations is
  drawn, the object's centre goes to the mean of its parts' zone centres, and a random rotation
  is kept when every part's centre then lies within OPPOSITION_TOLERANCE_M of the object's
  surface. The object sits between the parts, which can press on it from opposite sides, as
  the closing does (one force per part); the pipeline also starts the optimiser from that
  configuration. Not in the paper, and off by default (docs/architecture.md, departures).
"""

from __future__ import annotations

import hashlib
import json

import numpy as np
from scipy.spatial import cKDTree
from scipy.spatial.transform import Rotation
import torch
from torch import Tensor

from cotograsp_sdk.zones import PALM_ZONE_IDS, ZONES
from cotograsp_sdk.errors import CotoError
from cotograsp_sdk.hand import Hand
from cotograsp_sdk.handprint.workspace import sample_collision_free
from cotograsp_sdk.io import cached_arrays
from cotograsp_sdk.kinematics.surface import SELF_COLLISION_POINTS_PER_LINK
from cotograsp_sdk.paths import cache_dir
from cotograsp_sdk.ops.sampling import voxel_downsample

#: Configurations whose handprints make up a template's sub-workspace. Runs are seeded, so
#: every run of a topology samples poses from the same draw: 2000 (was 400) give 20 % more
#: points for Allegro M3, and on the iteration cells strict SR 40.6 -> 49.0 % (Allegro) and
#: 6.2 -> 6.2 % (Shadow) (docs/results.md). Drawn once per hand and topology, then cached
#: (_configurations): about 0.5 s (Allegro) / 1.2 s (Shadow) the first time.
SUB_WORKSPACE_CONFIGS = 2000
#: Voxel of the sub-workspace (seed: ~5 mm).
SUB_WORKSPACE_VOXEL_M = 0.005
#: Gap left between the palm and the hull point for palm topologies (metres): inside the 5 mm
#: contact gate, so the palm zones read as touching without the optimiser moving the object.
PALM_STANDOFF_M = 0.002
#: Rejection-sampling tries per palm-free pose before giving up.
MAX_PLACEMENT_TRIES = 200
#: Opposition poses: how far (metres) each part's zone centre may lie from the placed object's
#: surface, either side: about a fingertip pad's half-width, so every part starts at the surface.
OPPOSITION_TOLERANCE_M = 0.01


def random_rotation(rng: np.random.Generator) -> np.ndarray:
    """(3, 3) uniform random rotation: a normalised Gaussian quaternion (w, x, y, z drawn in
    that order, so seeded runs keep the poses they had)."""
    w, x, y, z = rng.normal(size=4)
    return Rotation.from_quat([x, y, z, w]).as_matrix()


class PoseSampler:
    def __init__(self, hand: Hand, seed: int = 0, opposition: bool = False):
        """opposition: palm-free poses by opposition (module docstring)."""
        self.hand = hand
        self.rng = np.random.default_rng(seed)
        self.opposition = opposition
        self._sub: dict[frozenset, np.ndarray] = {}
        self._parts: dict[frozenset, np.ndarray] = {}
        self._configs: dict[frozenset, np.ndarray] = {}
        hp = hand.handprint
        H = hp.at(hand.model, hand.model.pose("straight")[None])[0].detach()
        palm = torch.isin(hp.zone, torch.tensor(sorted(PALM_ZONE_IDS)))
        self.palm_points = H[palm, :3].numpy()
        self._palm_tree = cKDTree(self.palm_points)  # the clearance test's: the palm points never change
        self._surface: tuple[np.ndarray, cKDTree] | None = None  # the last surface given and its tree
        self.palm_centre = self.palm_points.mean(0)  # palm handprint centre, palm frame
        self._zone_points = {int(z): H[hp.zone == z, :3].numpy() for z in torch.unique(hp.zone[palm])}
        self.palm_dir = np.asarray(hand.spec.palm_direction, dtype=float)

    def reseed(self, seed: int) -> None:
        self.rng = np.random.default_rng(seed)

    def sub_workspace(self, zones: frozenset[int]) -> np.ndarray:
        """(V, 3) palm frame: the voxelised handprint points of `zones` over the drawn
        configurations, truncated by the YAML's pose_sampling bounds."""
        if zones not in self._sub:
            self._draw(zones)
        return self._sub[zones]

    def part_centres(self, zones: frozenset[int]) -> np.ndarray:
        """(C, P, 3) palm frame: per drawn configuration, the centre of each hand part's
        handprint points of `zones` (parts: each finger, the palm; taxonomy order)."""
        if zones not in self._parts:
            self._draw(zones)
        return self._parts[zones]

    def _draw(self, zones: frozenset[int]) -> None:
        # Its own generator per zone set (seeded by the set's bitmask): the sub-workspace of a
        # topology must not depend on which topologies this sampler served before (a bench
        # worker's order of units), or the same seed gives other grasps.
        q = self._configurations(zones)
        with torch.no_grad():
            H = self.hand.handprint.at(self.hand.model, q, normals=False)  # (C, N, 3)
        zone = self.hand.handprint.zone
        mask = torch.isin(zone, torch.tensor(sorted(zones)))
        pts = voxel_downsample(H[:, mask].reshape(-1, 3), SUB_WORKSPACE_VOXEL_M).numpy()
        self._sub[zones] = pts[self._in_bounds(pts)]
        parts = sorted({ZONES[int(z)][1] for z in torch.unique(zone[mask])})
        part = np.array([ZONES[int(z)][1] for z in zone])
        self._configs[zones] = q.numpy()
        self._parts[zones] = np.stack([H[:, torch.from_numpy(part == p) & mask].mean(1).numpy() for p in parts], axis=1)

    def _configurations(self, zones: frozenset[int]) -> Tensor:
        """(SUB_WORKSPACE_CONFIGS, D) radians: the self-collision-free configurations of a zone
        set's sub-workspace, drawn by its own generator and kept in the cache, keyed by what they
        depend on (drawing them took 0.5-1.2 s per topology and process)."""
        seed = sum(1 << z for z in zones)
        key = json.dumps({"spec": self.hand.model.embodiment.spec_hash, "seed": seed, "n": SUB_WORKSPACE_CONFIGS,
                          "points_per_link": SELF_COLLISION_POINTS_PER_LINK}, sort_keys=True)
        path = cache_dir() / "sub_workspaces" / f"{self.hand.spec.name}-{hashlib.sha256(key.encode()).hexdigest()[:16]}.npz"

        def build() -> dict[str, np.ndarray]:
            q, _ = sample_collision_free(self.hand.model, self.hand.collision, SUB_WORKSPACE_CONFIGS,
                                         torch.Generator().manual_seed(seed))
            return {"q": q.cpu().numpy()}

        shape = (SUB_WORKSPACE_CONFIGS, self.hand.model.dof)
        d = cached_arrays(path, build, usable=lambda a: "q" in a and a["q"].shape == shape)
        return torch.from_numpy(d["q"]).to(self.hand.model.device)

    def _in_bounds(self, pts: np.ndarray) -> np.ndarray:
        """(V,) bool: palm-frame points inside the YAML's workspace ball, in front of the palm
        and above the minimum height."""
        ps = self.hand.spec.pose_sampling
        centre = np.asarray(ps.workspace_centre_m)
        return (np.linalg.norm(pts - centre, axis=1) < ps.radius_m) \
            & ((pts - self.palm_centre) @ self.palm_dir > 0) & (pts @ np.asarray(ps.finger_direction) >= ps.min_height_m)

    def sample(self, zones: frozenset[int], hull_points: np.ndarray, hull_normals: np.ndarray,
               surface: np.ndarray) -> np.ndarray:
        """One T_palm_object. hull_points/normals: samples of the convex hull (object frame);
        surface: (P, 3) object surface samples for the clearance test."""
        return self.sample_with_configuration(zones, hull_points, hull_normals, surface)[0]

    def sample_with_configuration(self, zones: frozenset[int], hull_points: np.ndarray, hull_normals: np.ndarray,
                                  surface: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
        """As `sample`, with the (D,) joint configuration (radians) an opposition pose was made
        from, or None for the other poses."""
        if zones & PALM_ZONE_IDS:
            return self._palm_pose(hull_points, hull_normals, zones & PALM_ZONE_IDS), None
        if self.opposition and self.part_centres(zones).shape[1] >= 2:
            found = self._opposition_pose(zones, surface)
            if found is not None:
                return found
        return self._free_pose(zones, surface), None

    def palm_contact_centre(self, palm_zones: frozenset[int]) -> np.ndarray:
        """(3,) palm frame: where a palm topology's palm touches the object, the centre of its
        own palm zones' handprint points (the whole palm's centre if the hand has none of them).
        M9's support zones sit at the palm's edge, 3-4 cm from the palm's centre."""
        mine = [self._zone_points[z] for z in sorted(palm_zones) if z in self._zone_points]
        return np.concatenate(mine).mean(0) if mine else self.palm_centre

    def _palm_pose(self, hull_points: np.ndarray, hull_normals: np.ndarray, palm_zones: frozenset[int]) -> np.ndarray:
        i = self.rng.integers(len(hull_points))
        target = hull_points[i]
        # Flat onto the hull's face there: aimed at the volumetric centre instead, the palm met a
        # cube's face tilted, one palm edge touching, and 4 in 5 Shadow palm grasps missed a
        # requested palm zone (docs/results.md).
        approach = -hull_normals[i]
        # Rotation taking the palm direction to `approach`, then a random roll about it.
        R_align = _rotation_between(self.palm_dir, approach)
        roll = _axis_angle(approach, self.rng.uniform(0, 2 * np.pi))
        R_op = roll @ R_align  # palm frame -> object frame (rotation part)
        t_op = target + hull_normals[i] * PALM_STANDOFF_M - R_op @ self.palm_contact_centre(palm_zones)
        T_object_palm = np.eye(4)
        T_object_palm[:3, :3], T_object_palm[:3, 3] = R_op, t_op
        return np.linalg.inv(T_object_palm)

    def _opposition_pose(self, zones: frozenset[int], surface: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
        """One opposition pose (module docstring) and the configuration it was made from, or None
        when MAX_PLACEMENT_TRIES found none."""
        centres = self.part_centres(zones)
        surface_tree, palm_tree = self._surface_tree(surface), self._palm_tree
        clearance = self.hand.spec.pose_sampling.palm_clearance_m
        for _ in range(MAX_PLACEMENT_TRIES):
            i = self.rng.integers(len(centres))
            c = centres[i]  # (P, 3) palm frame
            R, t = random_rotation(self.rng), c.mean(0)
            if not self._in_bounds(t[None])[0]:
                continue
            if surface_tree.query((c - t) @ R)[0].max() > OPPOSITION_TOLERANCE_M:  # part centres, object frame
                continue
            if palm_tree.query(surface @ R.T + t)[0].min() >= clearance:
                T = np.eye(4)
                T[:3, :3], T[:3, 3] = R, t
                return T, self._configs[zones][i]
        return None

    def _surface_tree(self, surface: np.ndarray) -> cKDTree:
        """A k-d tree of `surface` (P, 3), rebuilt only when the surface changes (one object's
        run asks for it at every pose)."""
        if self._surface is None or not (self._surface[0].shape == surface.shape and np.array_equal(self._surface[0], surface)):
            self._surface = (surface.copy(), cKDTree(surface))
        return self._surface[1]

    def _free_pose(self, zones: frozenset[int], surface: np.ndarray) -> np.ndarray:
        sub = self.sub_workspace(zones)
        if len(sub) == 0:
            raise CotoError(f"{self.hand.name}: the sub-workspace of zones {sorted(zones)} is empty after truncation; "
                            "check pose_sampling in the hand's YAML")
        clearance = self.hand.spec.pose_sampling.palm_clearance_m
        palm_tree = self._palm_tree
        for _ in range(MAX_PLACEMENT_TRIES):
            R = random_rotation(self.rng)
            t = sub[self.rng.integers(len(sub))]
            placed = surface @ R.T + t
            if palm_tree.query(placed)[0].min() >= clearance:
                T = np.eye(4)
                T[:3, :3], T[:3, 3] = R, t
                return T
        raise CotoError(f"{self.hand.name}: could not place the object {MAX_PLACEMENT_TRIES} times with "
                        f"{clearance * 100:.0f} cm palm clearance inside the sub-workspace; the object is too large for "
                        "this palm-free topology")


def _axis_angle(axis: np.ndarray, angle: float) -> np.ndarray:
    return Rotation.from_rotvec(axis / np.linalg.norm(axis) * angle).as_matrix()


def _rotation_between(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    u, v = u / np.linalg.norm(u), v / np.linalg.norm(v)
    c = float(u @ v)
    axis = np.cross(u, v)
    if np.linalg.norm(axis) < 1e-9:
        if c > 0:
            return np.eye(3)
        perp = np.cross(u, [1.0, 0, 0] if abs(u[0]) < 0.9 else [0, 1.0, 0])
        return _axis_angle(perp, np.pi)
    return _axis_angle(axis, float(np.arctan2(np.linalg.norm(axis), c)))
