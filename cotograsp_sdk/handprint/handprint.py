"""The handprint H(Q): a fixed set of N_H active-surface points with zone ids (method.md section 2).

Built once at the straight pose: dense link-surface samples, kept where their normal
faces the zone's grasping direction (default: the palm direction, Eq. 12), labelled by
the zone partition, farthest-point-sampled to N_H. H(Q) moves those same link-local
points with FK, so point i is the same material point for every Q.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np
import torch
from torch import Tensor

from cotograsp_sdk.zones import NUM_CLASSES, PALM_ZONE_IDS
from cotograsp_sdk.errors import SpecError
from cotograsp_sdk.io import cached_arrays
from cotograsp_sdk.kinematics.collision_geometry import mesh_files
from cotograsp_sdk.paths import cache_dir
from cotograsp_sdk.kinematics.hand_model import HandModel
from cotograsp_sdk.kinematics.surface import LinkSurface, link_meshes, sample_link_surfaces, transform_points
from cotograsp_sdk.ops.sampling import farthest_point_sampling

DEFAULT_NUM_POINTS = 2048
#: Part of the handprint cache's key: raise it whenever build_handprint's output changes for the
#: same hand (the cache is keyed by the hand's files, not by this code).
HANDPRINT_CACHE_VERSION = 1
#: Zone id of points that are not in contact / not on the hand (network class 0).
BACKGROUND = 0


@dataclass
class Handprint:
    """Link-local handprint points, sorted by link."""

    points: Tensor  # (N, 3) metres, link frame
    normals: Tensor  # (N, 3) unit, link frame
    link_index: Tensor  # (N,) long, into hand.link_names
    zone: Tensor  # (N,) long, canonical zone id 1..22

    @property
    def num_points(self) -> int:
        return self.points.shape[0]

    def zone_ids(self) -> list[int]:
        return sorted(int(z) for z in torch.unique(self.zone))

    def at(self, hand: HandModel, q: Tensor, normals: bool = True) -> Tensor:
        """H(Q) for a batch of configurations.

        Args:
            q: (B, D) joint values, spec order, radians.
            normals: False: positions only (half the work, and half the backward pass).
        Returns:
            (B, N, 6) xyz (metres) + unit normal, palm frame; (B, N, 3) without normals.
        """
        T = hand.link_transforms(q)
        return self.from_transforms(T, normals)

    def from_transforms(self, T: Tensor, normals: bool = True) -> Tensor:
        """Same as `at`, from link transforms T (B, L, 4, 4) already computed."""
        # One matmul moves every point by its own link: row i of _blocks (N, 4L) holds point
        # i's homogeneous link-frame coordinates in its link's 4 columns (zeros elsewhere),
        # against every link's [R^T; t] stacked (4L, 3B). In the optimiser's inner loop (12-192
        # rows) this is 2.5-3x faster, forward and backward, than a small matmul per link,
        # multiplying by zeros included: the per-op cost, not the arithmetic, was the cost.
        B, L = T.shape[:2]
        stacked = T[:, :, :3, :].permute(1, 3, 0, 2).reshape(4 * L, 3 * B)  # [link, k] x [row, xyz]
        moved = (self._blocks(L, normals) @ stacked).view(-1, B, 3).transpose(0, 1)  # (B, N or 2N, 3)
        if normals:  # the normals' rows follow the points' (their 4th coordinate is 0: no translation)
            return torch.cat([moved[:, :self.num_points], moved[:, self.num_points:]], -1)
        return moved.contiguous()

    def coordinates_from_transforms(self, T: Tensor) -> Tensor:
        """(3, B, N) the points moved by link transforms T (B, L, 4, 4), coordinate-major: x, y
        and z each a contiguous (B, N) block. The same one matmul as from_transforms, in the
        order whose product needs no transpose, forward or backward (E_pen reads the whole
        surface per axis: the (B, N, 3) layout's copies were a fifth of an optimiser step)."""
        B, L = T.shape[:2]
        key = (L, "coordinates")
        if key not in self._block_cache:
            self._block_cache[key] = self._blocks(L, False).T.contiguous()  # (4L, N)
        stacked = T[:, :, :3, :].permute(2, 0, 1, 3).reshape(3 * B, 4 * L)  # [xyz, row] x [link, k]
        return (stacked @ self._block_cache[key]).view(3, B, -1)

    def _blocks(self, links: int, normals: bool) -> Tensor:
        """(N, 4 links), or (2N, 4 links) with the normals' rows after the points': see
        from_transforms. Built once per link count and kind."""
        key = (links, normals)
        if key not in self._block_cache:
            n = self.num_points
            rows = torch.arange(n, device=self.points.device)
            blocks = torch.zeros(2 * n if normals else n, links, 4, dtype=self.points.dtype, device=self.points.device)
            blocks[rows, self.link_index, :3] = self.points
            blocks[rows, self.link_index, 3] = 1
            if normals:
                blocks[n + rows, self.link_index, :3] = self.normals
            self._block_cache[key] = blocks.view(len(blocks), 4 * links)
        return self._block_cache[key]

    @cached_property
    def zone_points(self) -> tuple[Tensor, Tensor]:
        """Each zone's point indices, padded: index (NUM_CLASSES, P) long into the N points, in
        ascending order, and valid (NUM_CLASSES, P) bool (False in the padding and for zones
        without points), P the most points of one zone. A search among one zone's points reads
        P of them, not all N."""
        counts = torch.bincount(self.zone, minlength=NUM_CLASSES)
        index = torch.zeros(NUM_CLASSES, max(1, int(counts.max())), dtype=torch.long, device=self.zone.device)
        valid = torch.zeros_like(index, dtype=torch.bool)
        for z in range(NUM_CLASSES):
            mine = torch.nonzero(self.zone == z)[:, 0]
            index[z, :len(mine)], valid[z, :len(mine)] = mine, True
        return index, valid

    def subset(self, every: int) -> "Handprint":
        """Every `every`-th point (a coarser handprint for inner loops; each zone keeps points)."""
        idx = torch.arange(0, self.num_points, every, device=self.points.device)
        return Handprint(self.points[idx], self.normals[idx], self.link_index[idx], self.zone[idx])

    def __post_init__(self) -> None:
        # Sorted by link once (point i of every handprint, dataset and zone index is this order).
        order = torch.argsort(self.link_index, stable=True)
        for name in ("points", "normals", "link_index", "zone"):
            setattr(self, name, getattr(self, name)[order].contiguous())
        self._block_cache: dict[tuple[int, bool | str], Tensor] = {}


def _point_in_frame(hand: HandModel, T_straight: Tensor, frame: str, p_palm: Tensor) -> Tensor:
    T = T_straight[hand.link_names.index(frame)]
    return (p_palm - T[:3, 3]) @ T[:3, :3]


def assign_zones(hand: HandModel, surface: LinkSurface) -> tuple[Tensor, Tensor]:
    """Zone id of every dense sample (0 = none) and whether it is on the active surface.

    Returns:
        zone (M,) long and active (M,) bool.
    """
    spec = hand.spec
    T = hand.link_transforms(hand.pose("straight")[None])[0]  # (L, 4, 4) straight pose
    R = T[surface.link_index, :3, :3]
    p_palm = (R @ surface.points[..., None]).squeeze(-1) + T[surface.link_index, :3, 3]
    n_palm = (R @ surface.normals[..., None]).squeeze(-1)
    zone = torch.zeros(len(p_palm), dtype=torch.long)
    facing = torch.zeros_like(p_palm)
    palm_dir = torch.tensor(spec.palm_direction, dtype=hand.dtype)
    for entry in spec.zones:
        link_ids = torch.tensor([hand.link_names.index(n) for n in entry.links])
        match = (zone == 0) & torch.isin(surface.link_index, link_ids)
        for hs in entry.where:
            p_local = _point_in_frame(hand, T, hs.frame, p_palm)
            match &= p_local @ torch.tensor(hs.normal, dtype=hand.dtype) >= hs.offset_m
        zone[match] = entry.id
        if entry.facing is None:
            direction = palm_dir
        else:
            Rf = T[hand.link_names.index(entry.facing.frame), :3, :3]
            direction = Rf @ torch.tensor(entry.facing.direction, dtype=hand.dtype)
        facing[match] = direction
    cos = (n_palm * facing).sum(-1)
    is_palm = torch.isin(zone, torch.tensor(sorted(PALM_ZONE_IDS)))
    threshold = torch.where(is_palm, spec.handprint.palm_min_cos, spec.handprint.finger_min_cos)
    active = (zone > 0) & (cos > threshold)
    return zone, active


def build_handprint(hand: HandModel, num_points: int = DEFAULT_NUM_POINTS, seed: int = 0) -> Handprint:
    """Discretise the active grasping surface into `num_points` zone-labelled points."""
    meshes = link_meshes(hand)
    surface = sample_link_surfaces(hand, meshes, hand.spec.handprint.samples_per_cm2, seed=seed)
    zone, active = assign_zones(hand, surface)
    emb = hand.embodiment
    declared = hand.spec.zone_ids()
    present = set(int(z) for z in torch.unique(zone[active]))
    missing = [z for z in declared if z not in present]
    if missing:
        problems = []
        for i, entry in enumerate(hand.spec.zones):
            if entry.id in missing:
                problems.append((emb.line_of("zones", i), f"zones.{i}", f"zone {entry.id} gets no active surface points "
                                 f"(check its links, `where` filters and `facing` direction)"))
        raise SpecError(str(emb.spec_path), problems)
    idx = torch.nonzero(active).squeeze(1)
    if len(idx) < num_points:
        raise SpecError(str(emb.spec_path), [(emb.line_of("handprint"), "handprint.samples_per_cm2",
                        f"only {len(idx)} active surface samples for {num_points} handprint points; raise samples_per_cm2")])
    # FPS in the palm frame at the straight pose, so the spacing is uniform over the hand.
    T = hand.link_transforms(hand.pose("straight")[None])
    p_palm, _ = transform_points(T, surface.points[idx], surface.link_index[idx])
    chosen = idx[farthest_point_sampling(p_palm[0], num_points)]
    return Handprint(
        points=surface.points[chosen], normals=surface.normals[chosen],
        link_index=surface.link_index[chosen], zone=zone[chosen],
    )


def handprint_cache_path(hand: HandModel, num_points: int, seed: int = 0) -> Path:
    """Where the handprint of `hand` is cached: keyed by the spec and URDF (spec_hash), the bytes
    of every mesh the URDF names, the point count, the seed and HANDPRINT_CACHE_VERSION."""
    h = hashlib.sha256(json.dumps({"spec": hand.embodiment.spec_hash, "n_h": num_points, "seed": seed,
                                   "version": HANDPRINT_CACHE_VERSION}, sort_keys=True).encode())
    for f in mesh_files(hand.embodiment.urdf_path, hand.urdf):
        h.update(f.read_bytes())
    return cache_dir() / "handprints" / f"{hand.spec.name}-{h.hexdigest()[:16]}.npz"


def load_or_build_handprint(hand: HandModel, num_points: int = DEFAULT_NUM_POINTS, seed: int = 0) -> Handprint:
    """The cached handprint when present (the same tensors, bit for bit), else build_handprint's,
    cached atomically. Building it samples every link's surface densely: 0.4 s for the Allegro
    hand on this project's idle 2-core machine, 3.2 s beside a 2-worker bench, paid by every
    process that loaded a hand before this cache."""
    fields = ("points", "normals", "link_index", "zone")

    def build() -> dict[str, np.ndarray]:
        hp = build_handprint(hand, num_points, seed)
        return {k: getattr(hp, k).numpy() for k in fields}

    d = cached_arrays(handprint_cache_path(hand, num_points, seed), build)
    return Handprint(*(torch.from_numpy(d[k]) for k in fields))
