"""Onboard the real example-robot-data Allegro URDF (with meshes) from a YAML file alone.

The package is downloaded and the one folder extracted at test time (never committed,
never installed); skipped with the reason when the registry cannot be reached.
"""

from __future__ import annotations

import json

import pytest

from cotograsp_sdk.plugins.registry import get_registry
from helpers import run_cli, wheel_folder

PACKAGE = "example-robot-data==6.0.0"
PREFIX = "cmeel.prefix/share/example-robot-data/robots/allegro_hand_description/"


@pytest.fixture(scope="module")
def vendor_allegro(tmp_path_factory):
    return wheel_folder(PACKAGE, PREFIX, tmp_path_factory.mktemp("erd"))


def test_vendor_allegro_onboards_by_yaml_alone(capsys, tmp_path, monkeypatch, vendor_allegro):
    monkeypatch.setenv("COTO_HOME", str(tmp_path / "home"))
    ours = get_registry().get("allegro").spec_path.read_text()
    # Same kinematics and link names as ours; only the name and the URDF path differ.
    text = ours.replace("name: allegro", "name: erd-allegro").replace(
        "urdf: allegro_hand_right.urdf", "urdf: urdf/allegro_right_hand.urdf")
    yaml_path = vendor_allegro / "erd_allegro.yaml"
    yaml_path.write_text(text)
    code, out, err = run_cli(capsys, "embodiment", "validate", str(yaml_path))
    assert code == 0, err
    code, out, err = run_cli(capsys, "embodiment", "add", str(yaml_path))
    assert code == 0, err
    stored = tmp_path / "home" / "hands" / "erd-allegro"
    assert (stored / "urdf" / "allegro_right_hand.urdf").is_file()
    assert len(list((stored / "meshes").glob("*.STL"))) >= 10  # the visual meshes came along
    code, out, err = run_cli(capsys, "embodiment", "show", "erd-allegro", "--json")
    assert code == 0, err
    data = json.loads(out)
    assert data["source"] == "local" and len(data["joints"]) == 16
    assert {z["id"] for z in data["zones"]} == set(range(1, 18)) | {20, 21, 22}
    # Its visual meshes are package:// URIs, which PyBullet does not resolve: the physics URDF
    # leaves visuals out and names meshes by relative path, and the physics check loads it.
    from cotograsp_sdk.hand import load_hand
    from cotograsp_sdk.physics.protocol import PROTOCOLS
    from cotograsp_sdk.physics.simulate import HandSimulator

    assert "package://" not in (stored / "urdf" / "allegro_right_hand.pybullet.urdf").read_text()
    sim = HandSimulator(load_hand("erd-allegro"))
    try:
        sim._setup(PROTOCOLS["strict"])
        assert len(sim.joint_ids) == 16
    finally:
        sim.close()
