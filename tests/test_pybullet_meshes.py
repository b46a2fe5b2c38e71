"""Meshes PyBullet cannot load (GLB) pass validation with a note, are converted to OBJ when the
hand is added, and the stored hand loads into the physics check."""

from __future__ import annotations

import json

import pybullet as p
import trimesh

from cotograsp_sdk.hand import load_hand
from cotograsp_sdk.physics.protocol import PROTOCOLS
from cotograsp_sdk.physics.simulate import HandSimulator
from helpers import copy_builtin, run_cli

SPHERE = '<sphere radius="0.012"/>'
MESH = '<mesh filename="meshes/tip.glb"/>'


def _allegro_with_glb_tip(folder, mesh_bytes: bytes | None = None):
    """Our Allegro with the index fingertip (visual and collision) a GLB mesh of the same sphere."""
    yaml_path = copy_builtin("allegro", folder)
    (folder / "meshes").mkdir()
    if mesh_bytes is None:
        trimesh.creation.icosphere(subdivisions=3, radius=0.012).export(folder / "meshes" / "tip.glb")
    else:
        (folder / "meshes" / "tip.glb").write_bytes(mesh_bytes)
    urdf = folder / "allegro_hand_right.urdf"
    text = urdf.read_text()
    start = text.index('<link name="link_3.0_tip">')
    end = text.index("</link>", start)
    urdf.write_text(text[:start] + text[start:end].replace(SPHERE, MESH) + text[end:])
    yaml_path.write_text(yaml_path.read_text().replace("name: allegro", "name: glb-allegro"))
    return yaml_path


def test_glb_meshes_are_converted_at_add_and_the_stored_hand_loads(capsys, tmp_path, monkeypatch):
    monkeypatch.setenv("COTO_HOME", str(tmp_path / "home"))
    yaml_path = _allegro_with_glb_tip(tmp_path / "src")
    client = p.connect(p.DIRECT)
    try:  # the premise: PyBullet refuses the user's URDF as written
        try:
            p.loadURDF(str(yaml_path.with_name("allegro_hand_right.urdf")), physicsClientId=client)
            refused = False
        except p.error:
            refused = True
    finally:
        p.disconnect(client)
    assert refused
    code, out, err = run_cli(capsys, "embodiment", "validate", str(yaml_path))
    assert code == 0, err
    assert "1 meshes PyBullet cannot load as written" in out
    code, out, err = run_cli(capsys, "embodiment", "add", str(yaml_path), "--json")
    assert code == 0, err
    assert json.loads(out)["converted_meshes"] == ["meshes/tip.glb"]
    stored = tmp_path / "home" / "hands" / "glb-allegro"
    assert (stored / "meshes" / "tip.glb.obj").is_file()
    assert 'filename="meshes/tip.glb.obj"' in (stored / "allegro_hand_right.urdf").read_text()
    assert 'filename="meshes/tip.glb"' in yaml_path.with_name("allegro_hand_right.urdf").read_text()  # source untouched
    hand = load_hand("glb-allegro")
    sim = HandSimulator(hand)
    try:
        sim._setup(PROTOCOLS["strict"])  # loads the stored URDF into PyBullet
        tip = sim.link_index["link_3.0_tip"]
        assert p.getCollisionShapeData(sim.body, tip, physicsClientId=sim.client)[0][2] == p.GEOM_MESH
    finally:
        sim.close()


def test_an_unreadable_mesh_is_named(capsys, tmp_path):
    yaml_path = _allegro_with_glb_tip(tmp_path / "src", mesh_bytes=b"not a mesh")
    code, out, err = run_cli(capsys, "embodiment", "validate", str(yaml_path))
    assert code != 0
    assert "tip.glb" in err
