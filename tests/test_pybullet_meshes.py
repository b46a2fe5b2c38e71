"""The physics URDF (embodiment/pybullet_meshes.py): meshes PyBullet cannot load (GLB) pass
validation with a note and are converted when the hand is added; a concave link mesh is
replaced by its convex parts; the stored hand loads into the physics check."""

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
    assert "1 meshes are in formats PyBullet cannot load" in out
    code, out, err = run_cli(capsys, "embodiment", "add", str(yaml_path), "--json")
    assert code == 0, err
    physics = json.loads(out)["physics_urdf"]
    assert physics["converted"] == ["meshes/tip.glb"] and physics["decomposed"] == {}  # a sphere is its hull
    stored = tmp_path / "home" / "hands" / "glb-allegro"
    # The stored URDF stays the user's (its spec hash with it); the physics check gets its own.
    assert (stored / "allegro_hand_right.urdf").read_bytes() == yaml_path.with_name("allegro_hand_right.urdf").read_bytes()
    physics_urdf = (stored / "allegro_hand_right.pybullet.urdf").read_text()
    assert 'filename="pybullet_parts/link_3.0_tip_0.obj"' in physics_urdf and "<visual" not in physics_urdf
    assert (stored / "pybullet_parts" / "link_3.0_tip_0.obj").is_file()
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


def test_a_concave_link_mesh_is_decomposed_for_pybullet(capsys, tmp_path, monkeypatch):
    """A fingertip given as a bowl (a hemisphere shell): its hull is a solid half-ball, which
    PyBullet would collide with; the physics URDF gets its convex parts instead."""
    monkeypatch.setenv("COTO_HOME", str(tmp_path / "home"))
    bowl = trimesh.creation.icosphere(subdivisions=3, radius=0.012)
    bowl = bowl.slice_plane([0, 0, 0], [0, 0, -1])  # open at the top: hull 2.3 cm^3, shell ~0
    yaml_path = _allegro_with_glb_tip(tmp_path / "src")
    bowl.export(tmp_path / "src" / "meshes" / "tip.glb")
    code, out, err = run_cli(capsys, "embodiment", "add", str(yaml_path), "--json")
    assert code == 0, err
    decomposed = json.loads(out)["physics_urdf"]["decomposed"]
    assert set(decomposed) == {"link_3.0_tip"} and decomposed["link_3.0_tip"] >= 2
    physics_urdf = (tmp_path / "home" / "hands" / "glb-allegro" / "allegro_hand_right.pybullet.urdf").read_text()
    assert physics_urdf.count("pybullet_parts/link_3.0_tip_0_part") == decomposed["link_3.0_tip"]


def test_hull_stray_is_kept_by_mesh_content(tmp_path, monkeypatch):
    """The hull test's answer is cached on disk by the mesh's content: a second process asks
    the file, and a different mesh gets its own answer."""
    import trimesh

    from cotograsp_sdk.kinematics.collision_geometry import hull_stray_m

    monkeypatch.setenv("COTO_HOME", str(tmp_path / "home"))
    box = trimesh.creation.box(extents=[0.04, 0.02, 0.01])
    first = hull_stray_m(box)
    cached = list((tmp_path / "home" / "cache" / "hull_stray").iterdir())
    assert len(cached) == 1 and float(cached[0].read_text()) == first and first < 1e-4  # a box is its own hull
    cached[0].write_text("0.123")  # what a later process reads
    assert hull_stray_m(box.copy()) == 0.123
    ring = trimesh.creation.annulus(r_min=0.02, r_max=0.025, height=0.01)
    assert hull_stray_m(ring) > 0.01  # its hole: the hull strays far from the surface
    assert len(list((tmp_path / "home" / "cache" / "hull_stray").iterdir())) == 2
