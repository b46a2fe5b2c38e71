"""Shaded pictures (render/): checked against the image's own statistics, not stored pixels:
the object's and the hand's colours are there, the zones in contact show in their finger's
colour, and a scene with its zones neutral shows none."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from cotograsp_sdk.grasp_file import read_grasp_file
from cotograsp_sdk.hand import load_hand
from cotograsp_sdk.objects.geometry import ObjectGeometry
from cotograsp_sdk.objects.loading import load_object
from cotograsp_sdk.render.colours import ZONE_RGB
from cotograsp_sdk.render.scene import Scene, grasp_scene, hand_meshes, hand_scene
from cotograsp_sdk.render.sheet import save_sheet, save_turntable
from cotograsp_sdk.render.tiny import View, render_views
from cotograsp_sdk.zones import ZONES
from helpers import run_cli
from posed_grasps import write_posed_grasp_file


@pytest.fixture(scope="module")
def tripod(tmp_path_factory):
    hand = load_hand("allegro")
    path, *_ = write_posed_grasp_file(tmp_path_factory.mktemp("render"), hand, "M4")
    grasp_file = read_grasp_file(path, hand)
    obj = load_object(path.parent / "ball.stl")
    return hand, obj, ObjectGeometry(obj, resolution=40), grasp_file.grasps[0], path


def _blue(img):  # index-finger zones (Blues)
    r, g, b = (img[..., k].astype(int) for k in range(3))
    return (b > r + 40) & (b > g + 15)


def _red(img):  # thumb zones (Reds); the object's orange has far more green
    r, g, b = (img[..., k].astype(int) for k in range(3))
    return (r > g + 80) & (r > b + 60)


def _orange(img):  # the object
    r, g, b = (img[..., k].astype(int) for k in range(3))
    return (r > 150) & (g > 100) & (r > b + 60) & (g > b + 30)


def _grey(img):  # the hand's neutral links
    chroma = img.max(-1).astype(int) - img.min(-1)
    return (chroma < 25) & (img.max(-1) < 235)


def test_zone_palette_is_distinct_and_follows_the_fingers():
    assert set(ZONE_RGB) == set(ZONES)
    rgb = np.array([ZONE_RGB[z] for z in sorted(ZONES)])
    gaps = np.linalg.norm(rgb[:, None] - rgb[None], axis=-1) + np.eye(len(rgb))
    assert gaps.min() > 0.02  # no two zones share a colour
    index = [z for z, (_, part) in ZONES.items() if part == "index"]
    thumb = [z for z, (_, part) in ZONES.items() if part == "thumb"]
    assert all(ZONE_RGB[z][2] > ZONE_RGB[z][0] for z in index) and all(ZONE_RGB[z][0] > ZONE_RGB[z][2] for z in thumb)


def test_grasp_picture_shows_the_object_the_hand_and_the_zones_in_contact(tripod):
    hand, obj, geo, record, _ = tripod
    scene = grasp_scene(hand, obj, record, geo, title="tripod")
    assert {10, 11, 22} <= set(scene.legend_zones)  # the posed tripod touches index, middle and thumb tips
    assert len(scene.points.points) > 0 and set(scene.points.zone.tolist()) == set(scene.legend_zones)
    img = render_views(scene, [View(20.0)], 240, 240)[0]
    assert img.shape == (240, 240, 3) and img.dtype == np.uint8
    assert _orange(img).mean() > 0.02 and _grey(img).mean() > 0.02
    assert _blue(img).sum() > 20 and _red(img).sum() > 20
    # The same scene with the hand's zones neutral and no contact points: no zone colour left.
    neutral = Scene(hand_meshes(hand, record.q(hand)) + [m for m in scene.meshes if m.name == "object"], None,
                    scene.focus, scene.radius_m, scene.palm_normal, scene.up)
    img0 = render_views(neutral, [View(20.0)], 240, 240)[0]
    assert _blue(img0).sum() == 0 and _red(img0).sum() == 0 and _orange(img0).mean() > 0.02


def test_hand_picture_colours_only_the_zones_asked_for():
    hand = load_hand("allegro")
    q = hand.model.pose("straight").numpy()
    thumb_only = render_views(hand_scene(hand, q, zones={20, 21, 22}), [View(20.0)], 200, 200)[0]
    assert _red(thumb_only).sum() > 50 and _blue(thumb_only).sum() == 0
    every = render_views(hand_scene(hand, q), [View(20.0)], 200, 200)[0]
    assert _red(every).sum() > 50 and _blue(every).sum() > 50


def test_sheet_and_turntable_files(tripod, tmp_path):
    hand, obj, geo, record, _ = tripod
    scene = grasp_scene(hand, obj, record, geo, title="tripod")
    sheet = save_sheet(tmp_path / "sheet.png", scene, pixels=160)
    with Image.open(sheet) as im:
        assert im.format == "PNG" and im.width > 4 * 160 * 0.9  # four views side by side, then the legend
    gif = save_turntable(tmp_path / "turn.gif", scene, frames=4, pixels=96)
    with Image.open(gif) as im:
        assert im.format == "GIF" and im.n_frames == 4
    assert sorted(p.name for p in tmp_path.iterdir()) == ["sheet.png", "turn.gif"]  # no temporary files left


def test_render_commands(capsys, tripod, tmp_path):
    code, out, err = run_cli(capsys, "embodiment", "render", "allegro", "--out", str(tmp_path / "hand.png"))
    assert code == 0 and (tmp_path / "hand.png").stat().st_size > 10_000, err
    code, out, err = run_cli(capsys, "embodiment", "render", "allegro", "--style", "points", "--no-workspace",
                             "--out", str(tmp_path / "points.png"))
    assert code == 0 and (tmp_path / "points.png").is_file(), err
    code, out, err = run_cli(capsys, "topology", "show", "M3", "--hand", "allegro", "--render", str(tmp_path / "m3.gif"))
    with Image.open(tmp_path / "m3.gif") as im:
        assert code == 0 and im.n_frames > 1, err


def test_unknown_style_is_a_usage_error(capsys, tmp_path):
    with pytest.raises(SystemExit) as e:
        run_cli(capsys, "embodiment", "render", "allegro", "--style", "flat", "--out", str(tmp_path / "x.png"))
    assert e.value.code == 2 and "invalid choice: 'flat'" in capsys.readouterr().err
