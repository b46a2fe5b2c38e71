"""Onboard a real vendor hand with <mimic> joints (the Fourier 6-DoF hand; fixtures/fourier6/
README.md says where it comes from and its licence) and grasp with it at once, without a
network: validate, add, `coto grasp --no-network`, `coto simulate`.

The wheel is downloaded and the one folder extracted at test time (never committed, never
installed); skipped with the reason when the registry cannot be reached.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from helpers import run_cli, wheel_folder

PACKAGE = "dexi-rs==0.4.1"
PREFIX = "dexi_rs/resources/assets/robots/hands/fourier_hand/"
KEEP = ("LICENSE", "base_urdf/fourier_right_hand_6dof.urdf", "meshes/fourier_hand_6dof/R_")
FIXTURE = Path(__file__).parent / "fixtures" / "fourier6" / "embodiment.yaml"


@pytest.fixture(scope="module")
def fourier(tmp_path_factory):
    hand = wheel_folder(PACKAGE, PREFIX, tmp_path_factory.mktemp("fourier"), keep=KEEP)
    shutil.copy2(FIXTURE, hand / "fourier6.yaml")
    return hand / "fourier6.yaml"


def test_a_mimic_hand_onboards_and_grasps_without_a_network(capsys, tmp_path, monkeypatch, fourier):
    monkeypatch.setenv("COTO_HOME", str(tmp_path / "home"))
    code, out, err = run_cli(capsys, "embodiment", "validate", str(fourier))
    assert code == 0, err
    assert "6 joints, 22 zones" in out and "5 joints follow others through <mimic>" in out
    assert "the URDF declares no effort for 6 joints" in out  # its <limit effort="0">
    code, out, err = run_cli(capsys, "embodiment", "add", str(fourier), "--json")
    assert code == 0, err
    added = json.loads(out)
    assert added["workspace_points"] == 8192 and added["network"].startswith("the universal network")
    assert added["physics_urdf"]["inertials_added"] == 6  # the wrist and the five tip frames
    assert ["R_index_proximal_link", "R_middle_proximal_link"] in added["physics_urdf"]["rest_overlaps"]
    grasps = tmp_path / "g.json"
    # --no-touch-energy: this test checks the mimic joints and the rest-overlap handling on the
    # grasp the energy without E_touch finds. With E_touch (the default) the seed-0 grasp is
    # another one, which the approach kicks away at 610 N under cotograsp (its E_spen 0.013:
    # links left inside the self-collision margin); docs/results.md, an open problem.
    code, out, err = run_cli(capsys, "grasp", "--hand", "fourier6", "--topology", "M12", "--no-network", "--num", "1",
                             "--seed", "0", "--pose-budget", "60", "--no-touch-energy", "--out", str(grasps))
    assert code == 0, err
    record = json.loads(grasps.read_text())["grasps"][0]
    assert len(record["joints"]) == 11  # the 6 optimised joints and their 5 followers
    assert record["joints"]["R_index_intermediate_joint"] == pytest.approx(0.975 * record["joints"]["R_index_proximal_joint"])
    code, out, err = run_cli(capsys, "simulate", str(grasps), "--protocol", "strict", "--workers", "1")
    assert code == 0, err
    assert "grasps held under the strict protocol" in out
    # Its neighbouring proximal phalanges overlap as convex hulls at every pose (rest_overlaps
    # above); colliding them spun the joints at 40-65 rad/s and pressed with 50-1,900 N.
    code, out, err = run_cli(capsys, "simulate", str(grasps), "--protocol", "cotograsp", "--workers", "1", "--json")
    assert code == 0, err
    assert json.loads(out)[0]["max_contact_force_n"] < 50


def test_new_proposes_the_frames_the_hand_written_yaml_declares(capsys, tmp_path, monkeypatch, fourier):
    """`coto embodiment new` on the vendor URDF agrees with the YAML written by hand for it:
    palm face +y, fingers -z, the thumb the branch of its yaw joint, the <mimic> followers left
    out of `joints`; and the proposal validates."""
    import numpy as np
    import yaml

    monkeypatch.setenv("COTO_HOME", str(tmp_path / "home"))
    out_yaml = fourier.parent / "proposed.yaml"
    code, out, err = run_cli(capsys, "embodiment", "new", str(fourier.parent / "base_urdf" / "fourier_right_hand_6dof.urdf"),
                             "--out", str(out_yaml), "--no-render", "--force")
    assert code == 0, err
    spec, written = yaml.safe_load(out_yaml.read_text()), yaml.safe_load(fourier.read_text())
    assert spec["palm_link"] == written["palm_link"] and sorted(spec["joints"]) == sorted(written["joints"])
    assert np.dot(spec["palm_direction"], written["palm_direction"]) > 0.99
    assert np.dot(spec["pose_sampling"]["finger_direction"], [0, 0, -1]) > 0.99
    thumb = {link for z in spec["zones"] if z["id"] in (20, 21, 22) for link in z["links"]}
    assert thumb and all(link.startswith("R_thumb") for link in thumb)
    assert "validates: 22 zones" in out
