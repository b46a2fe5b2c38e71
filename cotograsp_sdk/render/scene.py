"""What a picture or the viewer shows: a Scene of posed meshes and zone-coloured points, all
in the palm frame (metres), renderer-agnostic. Built from a Hand at joints q, optionally with
a grasp record's object."""

from __future__ import annotations

import weakref
from dataclasses import dataclass, field

import numpy as np
import torch

from cotograsp_sdk.render.colours import HAND_RGBA, OBJECT_RGBA, ZONE_RGB

#: Radius of a drawn contact point (metres): visible at grasp scale (a 480-pixel picture of
#: a 15 cm scene shows it about 10 pixels wide).
POINT_RADIUS_M = 0.0025
#: Zone patches: link meshes are subdivided to edges of at most this (metres), then the faces
#: that straddle a zone border are halved PATCH_REFINE_ROUNDS times more, so a border on a
#: box-shaped link is drawn within about 2.5 mm, not along the box's 12 triangles, while a fine
#: mesh (Shadow's, 100k faces) keeps its size.
PATCH_EDGE_M = 0.01
PATCH_REFINE_ROUNDS = 2
#: A face belongs to the zone of its nearest handprint point on the same link if that point
#: lies within this (metres): the 2,048 handprint points lie about 7 mm apart; beyond, the
#: face is in no zone (the back of a finger).
PATCH_REACH_M = 0.008
#: The camera frames the object with this margin (x its bounding radius): the fingers
#: around it are in the picture, the forearm end of the hand need not be.
OBJECT_FRAME_MARGIN = 2.0
#: ... and every contact point with this much room to the picture's edge (metres).
CONTACT_FRAME_MARGIN_M = 0.01
#: A hand picture frames the hand's bounding sphere with this margin (a little white around it).
HAND_FRAME_MARGIN = 1.05


@dataclass
class SceneMesh:
    name: str  # a link name, or "object"
    vertices: np.ndarray  # (V, 3) metres, palm frame
    faces: np.ndarray  # (F, 3) vertex indices
    rgba: tuple[float, float, float, float]


@dataclass
class ScenePoints:
    points: np.ndarray  # (K, 3) metres, palm frame
    zone: np.ndarray  # (K,) canonical zone ids
    radius_m: float = POINT_RADIUS_M


@dataclass
class Scene:
    meshes: list[SceneMesh]
    points: ScenePoints | None
    focus: np.ndarray  # (3,) palm frame point the camera looks at
    radius_m: float  # the camera frames a sphere of this radius around `focus`
    palm_normal: np.ndarray  # (3,) unit, out of the palm (the embodiment's palm_direction)
    up: np.ndarray  # (3,) unit, drawn upwards: the fingers' direction, orthogonal to palm_normal
    title: str = ""
    legend_zones: list[int] = field(default_factory=list)  # zones named in the legend
    notes: list[str] = field(default_factory=list)  # lines under the title


def hand_meshes(hand, q: np.ndarray, zones: set[int] = frozenset()) -> list[SceneMesh]:
    """The hand's per-link collision meshes posed at joints q ((D,) radians, spec order); the
    surface patches of `zones` in their zone colours, the rest neutral."""
    T = hand.model.link_transforms(torch.as_tensor(np.asarray(q, dtype=np.float32))[None])[0].numpy()
    out = []
    for name, (verts, faces, face_zone) in zone_patches(hand).items():
        Ti = T[hand.model.link_names.index(name)]
        posed = verts @ Ti[:3, :3].T + Ti[:3, 3]
        coloured = np.isin(face_zone, sorted(zones))
        if (~coloured).any():
            out.append(SceneMesh(name, posed, faces[~coloured], HAND_RGBA))
        for zone_id in np.unique(face_zone[coloured]):
            out.append(SceneMesh(f"{name}/zone {zone_id}", posed, faces[face_zone == zone_id], (*ZONE_RGB[int(zone_id)], 1.0)))
    return out


_PATCHES: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()  # Hand -> zone_patches(hand)


def zone_patches(hand) -> dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """Per link: (V, 3) vertices (link frame, metres), (F, 3) faces of its subdivided collision
    mesh and (F,) the zone each face belongs to (0: none). Built once per Hand."""
    if hand not in _PATCHES:
        import trimesh
        from scipy.spatial import cKDTree

        pts = hand.handprint.points.numpy()
        link_of, zone = hand.handprint.link_index.numpy(), hand.handprint.zone.numpy()
        patches = {}
        for name, mesh in hand.meshes.items():
            verts, faces = trimesh.remesh.subdivide_to_size(mesh.vertices, mesh.faces, PATCH_EDGE_M, max_iter=12)
            mine = link_of == hand.model.link_names.index(name)
            if not mine.any():
                patches[name] = (np.asarray(verts), np.asarray(faces), np.zeros(len(faces), dtype=int))
                continue
            tree, zone_here = cKDTree(pts[mine]), zone[mine]

            def zone_at(x: np.ndarray) -> np.ndarray:
                dist, nearest = tree.query(x, distance_upper_bound=PATCH_REACH_M)
                return np.where(np.isfinite(dist), zone_here[np.minimum(nearest, len(zone_here) - 1)], 0)

            for _ in range(PATCH_REFINE_ROUNDS):
                corner = zone_at(verts)[faces]
                straddle = np.nonzero((corner != corner[:, :1]).any(1))[0]
                if not len(straddle):
                    break
                verts, faces = trimesh.remesh.subdivide(verts, faces, face_index=straddle)
            patches[name] = (np.asarray(verts), np.asarray(faces), zone_at(verts[faces].mean(1)))
        _PATCHES[hand] = patches
    return _PATCHES[hand]


def object_mesh(obj, T_palm_objectcentred: np.ndarray) -> SceneMesh:
    """The object's mesh (a point cloud's convex hull) placed in the palm frame."""
    if obj.mesh is not None:
        verts, faces = np.asarray(obj.mesh.vertices), np.asarray(obj.mesh.faces)
    else:
        import trimesh

        hull = trimesh.convex.convex_hull(obj.points)
        verts, faces = np.asarray(hull.vertices), np.asarray(hull.faces)
    T = np.asarray(T_palm_objectcentred)
    return SceneMesh("object", verts @ T[:3, :3].T + T[:3, 3], faces, OBJECT_RGBA)


def grasp_scene(hand, obj, record, geometry, which: str = "joints", title: str = "") -> Scene:
    """A grasp record of `obj` (GraspRecord) at its `which` joints: the hand, the object and the
    handprint points in contact (the recogniser's contact rule), coloured by zone."""
    q = record.q(hand, which)
    T = record.T_palm_objectcentred(obj)
    hp_object = hand.handprint_in_object(q, T)
    touching = hand.contacts(hp_object, geometry).numpy()
    hp_palm = hand.handprint_at(q)[0].numpy()
    points = ScenePoints(hp_palm[touching], hand.handprint.zone.numpy()[touching])
    obj_mesh = object_mesh(obj, T)
    centre = (obj_mesh.vertices.max(0) + obj_mesh.vertices.min(0)) / 2
    radius = OBJECT_FRAME_MARGIN * float(np.linalg.norm(obj_mesh.vertices - centre, axis=1).max())
    if len(points.points):
        radius = max(radius, float(np.linalg.norm(points.points - centre, axis=1).max()) + CONTACT_FRAME_MARGIN_M)
    in_contact = set(points.zone.tolist())
    return Scene(hand_meshes(hand, q, in_contact) + [obj_mesh], points, centre, radius, _unit(np.asarray(hand.spec.palm_direction, float)),
                 hand.measured_finger_direction(), title=title, legend_zones=sorted(in_contact),
                 notes=_grasp_notes(record))


def hand_scene(hand, q: np.ndarray, zones: set[int] | None = None, title: str = "") -> Scene:
    """The hand at joints q with its zones' surface patches coloured (only `zones`, if given),
    framed as a whole."""
    zones = set(hand.handprint.zone_ids()) if zones is None else set(zones)
    meshes = hand_meshes(hand, q, zones)
    verts = np.concatenate([m.vertices for m in meshes])
    centre = (verts.max(0) + verts.min(0)) / 2
    radius = float(np.linalg.norm(verts - centre, axis=1).max()) * HAND_FRAME_MARGIN
    return Scene(meshes, None, centre, radius, _unit(np.asarray(hand.spec.palm_direction, float)),
                 hand.measured_finger_direction(), title=title, legend_zones=sorted(zones))


def _grasp_notes(record) -> list[str]:
    r = record.recognition  # RecognitionRecord or None
    lines = [f"requested {record.requested_topology}, recognised "
             + (f"{r.label} (score {r.score:.2f})" if r else "(not recognised)")]
    for name, sim in record.simulation.items():
        lines.append(f"{name}: {'held' if sim.success else 'failed'} ({sim.reason})")
    return lines


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)
