"""The pictures the CLI and the bench make. A path ending in .gif is a turntable, any other a
multi-view sheet (PNG). `style="points"` keeps the matplotlib point view (viz.py), where the
points are the truth: handprints and workspaces."""

from __future__ import annotations

from pathlib import Path

from cotograsp_sdk.render.scene import grasp_scene, hand_scene
from cotograsp_sdk.render.sheet import save_sheet, save_turntable
from cotograsp_sdk.render.styles import check_style


def save_grasp_picture(path, hand, obj, record, geometry=None, title: str = "", style: str = "shaded") -> Path:
    """A grasp record of `obj` at its grasp joints; `geometry`: its ObjectGeometry (built if not given)."""
    check_style(style)
    if style == "points":
        from cotograsp_sdk.viz import render_record

        render_record(path, title, hand, obj, record)
        return Path(path)
    if geometry is None:
        from cotograsp_sdk.objects.geometry import ObjectGeometry

        geometry = ObjectGeometry(obj)
    scene = grasp_scene(hand, obj, record, geometry, title=title)
    return _save(path, scene)


def save_hand_picture(path, hand, pose: str = "straight", zones: set[int] | None = None, title: str = "",
                      style: str = "shaded", workspace: bool = False) -> Path:
    """The hand at a named pose, its zones (or only `zones`) coloured; `workspace` adds the
    canonical workspace's points (points style only: they are points)."""
    check_style(style)
    q = hand.model.pose(pose)
    if style == "points":
        from cotograsp_sdk.viz import render_handprint

        hp = hand.handprint
        pts = hp.at(hand.model, q[None])[0, :, :3].numpy()
        render_handprint(path, title, pts, hp.zone.numpy(), hand.workspace().points.numpy() if workspace else None,
                         highlight=zones)
        return Path(path)
    return _save(path, hand_scene(hand, q.numpy(), zones, title=title))


def _save(path, scene) -> Path:
    return save_turntable(path, scene) if str(path).lower().endswith(".gif") else save_sheet(path, scene)
