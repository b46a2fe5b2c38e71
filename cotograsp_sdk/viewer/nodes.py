"""The viewer's scene: the same geometry as the shaded pictures (render/scene.py), as viser
nodes. The palm frame is viser's world frame; the hand's links are frames moved by FK, so a
joint change sends 4x4 poses, not meshes."""

from __future__ import annotations

import numpy as np
import torch
from scipy.spatial.transform import Rotation

from cotograsp_sdk.render.colours import HAND_RGBA, OBJECT_RGBA, ZONE_RGB
from cotograsp_sdk.render.scene import zone_patches

#: Drawn point size (metres): contact and handprint points at grasp scale.
POINT_SIZE_M = 0.003
#: Workspace points are denser and only context: drawn smaller.
WORKSPACE_POINT_SIZE_M = 0.0015


def rgb255(rgb) -> tuple[int, int, int]:
    return tuple(int(round(255 * c)) for c in rgb[:3])


def wxyz(R: np.ndarray) -> np.ndarray:
    """Rotation matrix -> viser's (w, x, y, z) quaternion."""
    x, y, z, w = Rotation.from_matrix(R).as_quat()
    return np.array([w, x, y, z])


class HandNodes:
    """One frame per link with two versions of its mesh: plain, and with the zone patches in
    their colours (only `zones`, or every zone); `show_zones` switches between them."""

    def __init__(self, server, hand, root: str = "/hand", zones: set[int] | None = None):
        self.hand, self.server = hand, server
        self.frames, self.plain, self.zoned = {}, [], []
        for name, (verts, faces, face_zone) in zone_patches(hand).items():
            frame = server.scene.add_frame(f"{root}/{_safe(name)}", show_axes=False)
            self.frames[name] = frame
            self.plain.append(server.scene.add_mesh_simple(f"{root}/{_safe(name)}/plain", verts, faces,
                                                           color=rgb255(HAND_RGBA), flat_shading=True))
            colours = np.where(np.isin(face_zone, sorted(zones)), face_zone, 0) if zones is not None else face_zone
            for zone_id in np.unique(colours):
                rgb = HAND_RGBA if zone_id == 0 else ZONE_RGB[int(zone_id)]
                self.zoned.append(server.scene.add_mesh_simple(
                    f"{root}/{_safe(name)}/zone_{zone_id}", verts, faces[colours == zone_id], color=rgb255(rgb),
                    flat_shading=True, visible=False))

    def show_zones(self, on: bool) -> None:
        for m in self.zoned:
            m.visible = on
        for m in self.plain:
            m.visible = not on

    def set_joints(self, q: np.ndarray) -> None:
        """Pose the links at joints q ((D,) radians, spec order)."""
        T = self.hand.model.link_transforms(torch.as_tensor(np.asarray(q, dtype=np.float32))[None])[0].numpy()
        with self.server.atomic():
            for name, frame in self.frames.items():
                Ti = T[self.hand.model.link_names.index(name)]
                frame.position, frame.wxyz = Ti[:3, 3], wxyz(Ti[:3, :3])


def add_object(server, obj, name: str = "/object"):
    """The object's mesh (a point cloud's hull) in its centred frame, under a frame that the
    caller places with T_palm_objectcentred."""
    from cotograsp_sdk.render.scene import object_mesh

    frame = server.scene.add_frame(name, show_axes=False)
    mesh = object_mesh(obj, np.eye(4))
    server.scene.add_mesh_simple(f"{name}/mesh", mesh.vertices, mesh.faces, color=rgb255(OBJECT_RGBA), flat_shading=False)
    return frame


def place(frame, T: np.ndarray) -> None:
    frame.position, frame.wxyz = np.asarray(T)[:3, 3], wxyz(np.asarray(T)[:3, :3])


def zone_points(server, name: str, points: np.ndarray, zone: np.ndarray, size: float = POINT_SIZE_M, visible=True):
    colours = np.array([rgb255(ZONE_RGB[int(z)]) for z in zone], dtype=np.uint8).reshape(-1, 3)
    return server.scene.add_point_cloud(name, np.asarray(points, dtype=np.float32).reshape(-1, 3), colours,
                                        point_size=size, point_shape="circle", visible=visible)


#: The first camera stands this many scene radii from the focus (viser's default 50 deg
#: field of view shows a sphere of that radius with some room around it).
CAMERA_DISTANCE = 2.2


def frame_camera(server, hand, focus: np.ndarray, radius_m: float) -> None:
    """Up = the fingers' direction; the first camera looks at the palm from the side it faces."""
    n = np.asarray(hand.spec.palm_direction, dtype=float)
    n /= np.linalg.norm(n)
    up = hand.measured_finger_direction()
    server.scene.set_up_direction(tuple(up))
    side = np.cross(up, n)
    eye = focus + CAMERA_DISTANCE * radius_m * (0.8 * n + 0.45 * side + 0.35 * up)
    server.initial_camera.position = tuple(eye)
    server.initial_camera.look_at = tuple(focus)
    server.initial_camera.up = tuple(up)


def _safe(name: str) -> str:
    """A link name as a scene-tree path segment (viser splits on '/')."""
    return name.replace("/", "_")
