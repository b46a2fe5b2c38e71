"""Offscreen shaded images of a Scene with PyBullet's TinyRenderer: a software rasteriser in
the pybullet wheel the physics check already needs, so pictures need no display, GPU, OpenGL
library or extra package. Measured against the alternatives in docs/rendering.md."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pybullet as p

from cotograsp_sdk.render.colours import ZONE_RGB
from cotograsp_sdk.render.scene import Scene, SceneMesh, ScenePoints

#: Vertical field of view of the camera (degrees): narrow enough that perspective does not
#: bend a hand out of shape, wide enough to keep the camera close.
FIELD_OF_VIEW_DEG = 35.0
#: Light: ambient, diffuse and specular shares of TinyRenderer's one directional light.
LIGHT_AMBIENT, LIGHT_DIFFUSE, LIGHT_SPECULAR = 0.5, 0.5, 0.05
#: Background (RGB 0..255) where nothing is drawn: white, like the rest of the docs' figures.
BACKGROUND_RGB = (255, 255, 255)


@dataclass(frozen=True)
class View:
    """A camera on a sphere around the scene's focus. azimuth 0 looks at the palm from the
    side it faces (through the object); azimuth turns about the scene's `up`; elevation lifts
    the camera towards `up`."""

    azimuth_deg: float
    elevation_deg: float = 20.0


#: The multi-view sheet: four sides, the first from where the palm faces.
SHEET_VIEWS = (View(20.0), View(110.0), View(200.0), View(290.0))


def camera_eye(scene: Scene, view: View) -> np.ndarray:
    """(3,) palm frame position of the camera."""
    n, u = scene.palm_normal, scene.up
    s = np.cross(u, n)
    a, e = np.radians(view.azimuth_deg), np.radians(view.elevation_deg)
    direction = np.cos(e) * (np.cos(a) * n + np.sin(a) * s) + np.sin(e) * u
    distance = scene.radius_m / np.sin(np.radians(FIELD_OF_VIEW_DEG) / 2)
    return scene.focus + distance * direction


def render_views(scene: Scene, views, width: int = 480, height: int = 480) -> list[np.ndarray]:
    """One (height, width, 3) uint8 image per view."""
    c = p.connect(p.DIRECT)
    try:
        for mesh in scene.meshes:
            _add_mesh(c, mesh)
        if scene.points is not None and len(scene.points.points):
            _add_points(c, scene.points)
        return [_shoot(c, scene, v, width, height) for v in views]
    finally:
        p.disconnect(c)


def _add_mesh(c: int, mesh: SceneMesh) -> None:
    # Unshared vertices with face normals: flat shading, so a box's faces read as faces
    # (shared vertices average the normals across the edges and smear the shading).
    v = mesh.vertices[mesh.faces].reshape(-1, 3)
    e1 = mesh.vertices[mesh.faces[:, 1]] - mesh.vertices[mesh.faces[:, 0]]
    e2 = mesh.vertices[mesh.faces[:, 2]] - mesh.vertices[mesh.faces[:, 0]]
    nrm = np.cross(e1, e2)
    nrm /= np.maximum(np.linalg.norm(nrm, axis=1, keepdims=True), 1e-12)
    vs = p.createVisualShape(p.GEOM_MESH, vertices=v.tolist(), indices=list(range(len(v))),
                             normals=np.repeat(nrm, 3, axis=0).tolist(), rgbaColor=list(mesh.rgba), physicsClientId=c)
    p.createMultiBody(0, -1, vs, physicsClientId=c)


def _add_points(c: int, pts: ScenePoints) -> None:
    for zone_id in np.unique(pts.zone):
        rgb = ZONE_RGB[int(zone_id)]
        vs = p.createVisualShape(p.GEOM_SPHERE, radius=pts.radius_m, physicsClientId=c)
        for xyz in pts.points[pts.zone == zone_id]:
            # The colour is set on the body: TinyRenderer draws a sphere shape's own rgbaColor white.
            body = p.createMultiBody(0, -1, vs, basePosition=xyz.tolist(), physicsClientId=c)
            p.changeVisualShape(body, -1, rgbaColor=[*rgb, 1.0], physicsClientId=c)


def _shoot(c: int, scene: Scene, view: View, width: int, height: int) -> np.ndarray:
    eye = camera_eye(scene, view)
    V = p.computeViewMatrix(eye.tolist(), scene.focus.tolist(), scene.up.tolist(), physicsClientId=c)
    distance = float(np.linalg.norm(eye - scene.focus))
    P = p.computeProjectionMatrixFOV(FIELD_OF_VIEW_DEG, width / height, max(distance - 3 * scene.radius_m, 1e-3),
                                     distance + 3 * scene.radius_m, physicsClientId=c)
    light = (eye - scene.focus) / distance + 0.5 * scene.up  # from behind the camera, a little above
    _, _, rgba, _, seg = p.getCameraImage(width, height, V, P, renderer=p.ER_TINY_RENDERER, shadow=0,
                                          lightDirection=light.tolist(), lightAmbientCoeff=LIGHT_AMBIENT,
                                          lightDiffuseCoeff=LIGHT_DIFFUSE, lightSpecularCoeff=LIGHT_SPECULAR,
                                          physicsClientId=c)
    img = np.asarray(rgba, dtype=np.uint8).reshape(height, width, 4)[:, :, :3].copy()
    img[np.asarray(seg).reshape(height, width) < 0] = BACKGROUND_RGB
    return img
