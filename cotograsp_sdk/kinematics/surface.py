"""Surface samples of every link (link frames) and the self-collision test built on them."""

from __future__ import annotations

import logging
from contextlib import contextmanager
from dataclasses import dataclass
from functools import cached_property

import numpy as np
import torch
import trimesh
from torch import Tensor

from cotograsp_sdk.errors import SpecError
from cotograsp_sdk.kinematics.collision_geometry import link_collision_meshes, merge_link_shapes
from cotograsp_sdk.kinematics.hand_model import HandModel

#: Surface samples per link for the self-collision test; with min_distance_m = 2 mm this
#: resolves penetrations of a few millimetres on finger-sized links (spacing ~4-7 mm).
SELF_COLLISION_POINTS_PER_LINK = 64
#: Most dense surface samples of one hand (the shipped hands take 70k-120k): bounds the
#: handprint's memory to about 100 MB whatever the URDF and samples_per_cm2 say.
MAX_SURFACE_SAMPLES = 2_000_000
#: Spacing (metres) of the even whole-surface samples the optimiser's E_pen tests against the
#: object. The handprint holds only the surface that faces the grasp, and the 64
#: self-collision samples of the palm lie 17 mm apart: both let a cube's edge 7 mm into the
#: palm unseen, where PyBullet then found 10-16 mm. At 5 mm an edge can stay unseen to about
#: half the spacing (2.5 mm), inside the final check's 5 mm with PyBullet's ~1.4 mm margin.
PENETRATION_SAMPLE_SPACING_M = 0.005
#: Configurations tested per chunk (bounds the near-pair distance tensors to a few hundred MB).
SELF_COLLISION_CHUNK = 256
#: Each link's self-collision samples are also split into this many slices along the link's
#: long axis, each with its bounding sphere: a pair whose slices all stay apart skips the
#: point-to-point test. A finger link's one sphere overlaps its neighbour's at every pose; on
#: the Shadow hand 36 of 118 pairs per random configuration needed the 64 x 64 test, and
#: sampling the 2,000 configurations of a topology's sub-workspace took 2.9 s. Must divide
#: SELF_COLLISION_POINTS_PER_LINK.
SELF_COLLISION_SLICES = 8
#: A pair is skipped only when its slices stay apart by this much more than min_distance_m
#: (metres): far above float32 error of the distances, so the test's verdicts are unchanged.
SELF_COLLISION_SKIP_SLACK_M = 1e-5
if SELF_COLLISION_POINTS_PER_LINK % SELF_COLLISION_SLICES:
    raise ValueError("SELF_COLLISION_SLICES must divide SELF_COLLISION_POINTS_PER_LINK")


@dataclass
class LinkSurface:
    """Dense surface samples of all links, each in its own link frame."""

    points: Tensor  # (M, 3) metres, link frame
    normals: Tensor  # (M, 3) unit outward normals, link frame
    link_index: Tensor  # (M,) long, index into HandModel.link_names


def link_meshes(hand: HandModel) -> dict[str, trimesh.Trimesh]:
    """One merged collision surface per link that has collision geometry."""
    raw = link_collision_meshes(hand.embodiment.urdf_path, hand.urdf)
    return {name: merge_link_shapes(shapes) for name, shapes in raw.items()}


def sample_link_surfaces(hand: HandModel, meshes: dict[str, trimesh.Trimesh], per_cm2: float, seed: int = 0) -> LinkSurface:
    """Area-weighted random samples (`per_cm2` per square centimetre, at least 32 per link);
    at most MAX_SURFACE_SAMPLES in all (a SpecError names samples_per_cm2 beyond that)."""
    def count(mesh: trimesh.Trimesh) -> int:
        return max(32, int(round(mesh.area * 1e4 * per_cm2)))

    total = sum(count(mesh) for mesh in meshes.values())
    if total > MAX_SURFACE_SAMPLES:
        emb = hand.embodiment
        area = sum(mesh.area for mesh in meshes.values()) * 1e4
        raise SpecError(str(emb.spec_path), [(emb.line_of("handprint"), "handprint.samples_per_cm2",
            f"{per_cm2:g} per cm^2 on {area:.0f} cm^2 of link surface is {total} samples, more than "
            f"{MAX_SURFACE_SAMPLES}; lower samples_per_cm2 (or check the URDF's units)")])
    return _link_surface(hand, meshes, lambda mesh: trimesh.sample.sample_surface(mesh, count(mesh), seed=seed))


def even_surface_samples(hand: HandModel, meshes: dict[str, trimesh.Trimesh],
                         spacing_m: float = PENETRATION_SAMPLE_SPACING_M) -> LinkSurface:
    """Samples of every link's whole surface about `spacing_m` apart (at least 8 per link)."""

    def sample(mesh: trimesh.Trimesh):
        with _quiet_trimesh():  # it logs "only got N/M samples!" when the spacing rule drops some
            count = max(8, int(np.ceil(mesh.area / spacing_m ** 2)))
            return trimesh.sample.sample_surface_even(mesh, count, radius=spacing_m * 0.5, seed=0)

    return _link_surface(hand, meshes, sample)


def _link_surface(hand: HandModel, meshes: dict[str, trimesh.Trimesh], sample) -> LinkSurface:
    """Every link's samples, `sample(mesh) -> (points, face indices)`, with their face normals."""
    pts, nrm, idx = [], [], []
    for name, mesh in meshes.items():
        p, face = sample(mesh)
        pts.append(np.asarray(p))
        nrm.append(mesh.face_normals[face])
        idx.append(np.full(len(p), hand.link_names.index(name)))
    return LinkSurface(
        points=torch.tensor(np.concatenate(pts), dtype=hand.dtype),
        normals=torch.tensor(np.concatenate(nrm), dtype=hand.dtype),
        link_index=torch.tensor(np.concatenate(idx), dtype=torch.long),
    )


def transform_points(T: Tensor, points: Tensor, link_index: Tensor, normals: Tensor | None = None) -> tuple[Tensor, Tensor | None]:
    """Move link-frame points into the palm frame.

    Args:
        T: (B, L, 4, 4) T_palm_link.
        points: (N, 3) link frame; link_index: (N,) long; normals: (N, 3) or None.
    Returns:
        (B, N, 3) points and (B, N, 3) normals (or None), palm frame.
    """
    R = T[:, link_index, :3, :3]  # (B, N, 3, 3)
    t = T[:, link_index, :3, 3]
    p = (R @ points[None, :, :, None]).squeeze(-1) + t
    n = (R @ normals[None, :, :, None]).squeeze(-1) if normals is not None else None
    return p, n


@contextmanager
def _quiet_trimesh():
    """trimesh's log held at ERROR inside the block (its warnings are handled by the caller)."""
    log = logging.getLogger("trimesh")
    level = log.level
    log.setLevel(logging.ERROR)
    try:
        yield
    finally:
        log.setLevel(level)


class SelfCollision:
    """Approximate self-collision test: two links collide when any of their surface samples
    are closer than `spec.self_collision.min_distance_m`. Parent-child links (ignoring links
    without geometry in between) and the spec's ignore_pairs are exempt."""

    def __init__(self, hand: HandModel, meshes: dict[str, trimesh.Trimesh]):
        self.hand = hand
        self.min_distance_m = hand.spec.self_collision.min_distance_m
        names = sorted(meshes, key=hand.link_names.index)
        self.link_names = names
        pts = []
        for name in names:
            with _quiet_trimesh():  # it logs "only got N/M samples!" for every small link; topped up below
                p, _ = trimesh.sample.sample_surface_even(meshes[name], SELF_COLLISION_POINTS_PER_LINK * 2, seed=0)
            p = np.asarray(p)
            if len(p) < SELF_COLLISION_POINTS_PER_LINK:  # even sampling can return fewer
                extra, _ = trimesh.sample.sample_surface(meshes[name], SELF_COLLISION_POINTS_PER_LINK - len(p), seed=0)
                p = np.concatenate([p, extra])
            pts.append(p[:SELF_COLLISION_POINTS_PER_LINK])
        self.points = torch.tensor(np.stack(pts), dtype=hand.dtype)  # (G, P, 3) link frames
        self.centre = self.points.mean(1)  # (G, 3) link frames: each link's bounding sphere ...
        self.radius = (self.points - self.centre[:, None]).norm(dim=-1).amax(1)  # (G,) metres
        self.slice_centre, self.slice_radius = _slice_spheres(self.points)  # (G, S, 3) link frames, (G, S) metres
        self.link_idx = torch.tensor([hand.link_names.index(n) for n in names])
        ignored = {frozenset(p) for p in hand.spec.self_collision.ignore_pairs}
        geometric_parent = {}
        for name in names:
            parent = hand.parent_of.get(name)
            while parent is not None and parent not in meshes:
                parent = hand.parent_of.get(parent)
            geometric_parent[name] = parent
        pairs = []
        for i, a in enumerate(names):
            for j in range(i + 1, len(names)):
                b = names[j]
                if frozenset((a, b)) in ignored or geometric_parent[a] == b or geometric_parent[b] == a:
                    continue
                pairs.append((i, j))
        self.pairs = torch.tensor(pairs, dtype=torch.long).reshape(-1, 2)

    def centroid_gaps(self, T: Tensor) -> Tensor:
        """(B, n_pairs) metres: distances between the centroids of each checked pair, T (B, L, 4, 4)
        T_palm_link of every link."""
        T = T[:, self.link_idx]
        c = (T[:, :, :3, :3] @ self.centre[None, :, :, None]).squeeze(-1) + T[:, :, :3, 3]  # (B, G, 3)
        return (c[:, self.pairs[:, 0]] - c[:, self.pairs[:, 1]]).norm(dim=-1)

    def slice_centres(self, T: Tensor) -> Tensor:
        """(B, G, S, 3) palm frame: each checked link's slice centres, T (B, L, 4, 4) T_palm_link
        of every link."""
        T = T[:, self.link_idx]
        return (T[:, :, None, :3, :3] @ self.slice_centre[None, :, :, :, None]).squeeze(-1) + T[:, :, None, :3, 3]

    def slice_gaps(self, T: Tensor) -> Tensor:
        """(B, n_pairs, S, S) metres: distances between the slice centres of each checked pair."""
        c = self.slice_centres(T)
        return torch.cdist(c[:, self.pairs[:, 0]], c[:, self.pairs[:, 1]])

    @cached_property
    def rest_slice_gaps(self) -> Tensor:
        """(n_pairs, S, S) metres: slice_gaps at the straight pose (how near each pair is by build)."""
        with torch.no_grad():
            return self.slice_gaps(self.hand.link_transforms(self.hand.pose("straight")[None]))[0]

    @cached_property
    def slice_margin(self) -> Tensor:
        """(n_pairs, S, S) metres: how near two slice centres may come before the sliced E_spen
        counts it, the spec's spen_margin_m, or their distance at the straight pose where that is
        less (links near each other by build are only kept from coming nearer)."""
        return self.rest_slice_gaps.clamp(max=self.hand.spec.self_collision.spen_margin_m)

    def sliced_penetration(self, T: Tensor) -> Tensor:
        """(B,) metres: the sliced E_spen, per checked link pair the hinge of its nearest slice
        pair, relu(slice_margin - gap), summed. T (B, L, 4, 4) T_palm_link of every link.

        A pair whose centroids lie farther apart than both links' slice reach plus its largest
        margin cannot have a slice pair inside the margin: it is skipped (same value, about a
        fifth of the pairs left at grasp-like configurations)."""
        c = self.slice_centres(T)
        a, b = self.pairs[:, 0], self.pairs[:, 1]
        with torch.no_grad():
            lower = self.centroid_gaps(T) - self._slice_reach[a] - self._slice_reach[b]
            rows, pairs = torch.nonzero(lower < self.slice_margin.amax(dim=(-1, -2)), as_tuple=True)
        gap = torch.cdist(c[rows, a[pairs]], c[rows, b[pairs]])  # (n, S, S)
        hinge = torch.relu(self.slice_margin[pairs] - gap).amax(dim=(-1, -2))
        return torch.zeros(len(T), dtype=c.dtype, device=c.device).index_add(0, rows, hinge)

    @cached_property
    def _slice_reach(self) -> Tensor:
        """(G,) metres: the farthest slice centre from its link's centroid."""
        return (self.slice_centre - self.centre[:, None]).norm(dim=-1).amax(1)

    def colliding_pairs(self, q: Tensor) -> Tensor:
        """(B, n_pairs) bool: which checked link pairs are closer than the margin."""
        out = []
        reach = self.radius[self.pairs[:, 0]] + self.radius[self.pairs[:, 1]] + self.min_distance_m
        with torch.no_grad():
            for q_chunk in torch.split(q, SELF_COLLISION_CHUNK):
                T = self.hand.link_transforms(q_chunk)[:, self.link_idx]  # (b, G, 4, 4)
                c = (T[:, :, :3, :3] @ self.centre[None, :, :, None]).squeeze(-1) + T[:, :, :3, 3]
                near = (c[:, self.pairs[:, 0]] - c[:, self.pairs[:, 1]]).norm(dim=-1) < reach  # (b, n_pairs)
                hit = torch.zeros_like(near)
                bi, pi = torch.nonzero(near, as_tuple=True)
                ga, gb = self.pairs[pi, 0], self.pairs[pi, 1]
                # Pairs whose bounding spheres overlap: their slices' spheres next, then only
                # the pairs with slices that come near get the point-to-point test.
                sa, sb = _moved(T, bi, ga, self.slice_centre), _moved(T, bi, gb, self.slice_centre)  # (n, S, 3)
                apart = (torch.cdist(sa, sb) - self.slice_radius[ga][:, :, None] - self.slice_radius[gb][:, None]).amin(dim=(-1, -2))
                test = apart <= self.min_distance_m + SELF_COLLISION_SKIP_SLACK_M
                bi, pi, ga, gb = bi[test], pi[test], ga[test], gb[test]
                if len(bi):
                    pa, pb = _moved(T, bi, ga, self.points), _moved(T, bi, gb, self.points)  # (n, P, 3)
                    hit[bi, pi] = torch.cdist(pa, pb).amin(dim=(-1, -2)) < self.min_distance_m
                out.append(hit)
        return torch.cat(out)

    def collides(self, q: Tensor) -> Tensor:
        """(B,) bool: True where configuration q (B, D) has a self-collision."""
        return self.colliding_pairs(q).any(dim=1)

    def describe(self, q: Tensor) -> list[tuple[str, str]]:
        """The colliding link-name pairs of one configuration q (D,)."""
        hits = self.colliding_pairs(q[None])[0]
        return [(self.link_names[int(i)], self.link_names[int(j)]) for i, j in self.pairs[hits]]


def _moved(T: Tensor, config: Tensor, link: Tensor, points: Tensor) -> Tensor:
    """Link-frame points (G, P, 3) of links `link` (n,) moved by T (b, G, 4, 4) of
    configurations `config` (n,): (n, P, 3) palm frame."""
    return torch.bmm(points[link], T[config, link, :3, :3].transpose(1, 2)) + T[config, link, None, :3, 3]


def _slice_spheres(points: Tensor) -> tuple[Tensor, Tensor]:
    """Per link (points (G, P, 3), link frame) SELF_COLLISION_SLICES equal slices of its
    points along its principal axis: their centres (G, S, 3) and bounding radii (G, S), metres."""
    centred = points - points.mean(1, keepdim=True)
    axis = torch.linalg.svd(centred, full_matrices=False).Vh[:, 0]  # (G, 3)
    order = (centred @ axis[:, :, None]).squeeze(-1).argsort(1)  # (G, P)
    sliced = torch.gather(points, 1, order[..., None].expand(-1, -1, 3)).view(
        len(points), SELF_COLLISION_SLICES, -1, 3)  # (G, S, P/S, 3)
    centre = sliced.mean(2)
    return centre, (sliced - centre[:, :, None]).norm(dim=-1).amax(2)
