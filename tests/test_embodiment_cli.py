"""`coto embodiment ...` end to end, including every bad-input case of the foundation issue."""

from __future__ import annotations

import json
import re

import pytest

from cotograsp_sdk.paths import local_hands_dir
from helpers import copy_builtin, run_cli


@pytest.fixture
def home(tmp_path, monkeypatch):
    monkeypatch.setenv("COTO_HOME", str(tmp_path / "home"))
    return tmp_path / "home"


def test_help_lists_every_command(capsys):
    with pytest.raises(SystemExit) as exc:
        from cotograsp_cli.main import main

        main(["--help"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    assert "embodiment" in out and "list, inspect" in out


def test_list_shows_builtin_hands_with_package_source(capsys, home):
    code, out, _ = run_cli(capsys, "embodiment", "list", "--json")
    assert code == 0
    rows = {r["name"]: r for r in json.loads(out)}
    assert rows["allegro"]["dof"] == 16 and rows["shadow"]["dof"] == 22
    assert 18 not in rows["allegro"]["zones"] and 19 not in rows["allegro"]["zones"]
    assert rows["allegro"]["source"].startswith("package cotograsp-allegro")


def test_show_json_is_stable(capsys, home):
    code, out, _ = run_cli(capsys, "embodiment", "show", "allegro", "--json")
    assert code == 0
    data = json.loads(out)
    assert list(data) == ["name", "version", "description", "source", "spec_path", "spec_hash", "urdf", "palm_link",
                          "palm_direction", "joints", "zones", "handprint_points", "workspace", "checkpoint"]
    assert len(data["joints"]) == 16 and data["joints"][12]["lower_rad"] == pytest.approx(0.263)
    assert sum(z["handprint_points"] for z in data["zones"]) == 2048


def test_render_writes_png(capsys, home, tmp_path):
    out_png = tmp_path / "hand.png"
    code, _, _ = run_cli(capsys, "embodiment", "render", "shadow", "--out", str(out_png), "--no-workspace")
    assert code == 0 and out_png.read_bytes()[:4] == b"\x89PNG"


def test_add_then_use_by_name_then_remove(capsys, home, tmp_path):
    yaml_path = copy_builtin("allegro", tmp_path / "myhand")
    yaml_path.write_text(yaml_path.read_text().replace("name: allegro", "name: myhand"))
    code, out, err = run_cli(capsys, "embodiment", "add", str(yaml_path))
    assert code == 0, err
    assert (local_hands_dir() / "myhand" / "embodiment.yaml").is_file()
    # add builds the workspace, and says which network the hand will use: no checkpoint was
    # copied, and a renamed copy of the shipped Allegro shares its network (handprint/fingerprint.py;
    # the no-checkpoint statement: test_fingerprint.py)
    assert re.search(r"workspace: 8192 points \(.*myhand-[0-9a-f]{16}\.npz\)", out), out
    assert re.search(r"network: \S*cotograsp_allegro/checkpoint/model.safetensors \(trained for hand 'allegro'", out), out
    code, out, err = run_cli(capsys, "grasp", "--hand", "myhand", "--topology", "M3", "--no-network", "--num", "1",
                             "--out", str(tmp_path / "g.json"))
    assert code == 0, err
    assert json.loads((tmp_path / "g.json").read_text())["grasps"][0]["requested_topology"] == "M3"
    code, out, _ = run_cli(capsys, "embodiment", "list", "--json")
    assert {r["name"]: r["source"] for r in json.loads(out)}["myhand"] == "local"
    code, out, _ = run_cli(capsys, "embodiment", "show", "myhand", "--json")
    assert code == 0 and json.loads(out)["source"] == "local"
    code, out, _ = run_cli(capsys, "embodiment", "remove", "myhand")
    assert code == 0
    code, out, _ = run_cli(capsys, "embodiment", "list", "--json")
    assert "myhand" not in {r["name"] for r in json.loads(out)}


def test_add_refuses_a_name_taken_by_a_package(capsys, home, tmp_path):
    yaml_path = copy_builtin("allegro", tmp_path / "dup")
    code, _, err = run_cli(capsys, "embodiment", "add", str(yaml_path))
    assert code == 1 and "already registered by package cotograsp-allegro" in err
    assert not local_hands_dir().exists() or not any(local_hands_dir().iterdir())


def test_remove_refuses_a_package_hand(capsys, home):
    code, _, err = run_cli(capsys, "embodiment", "remove", "shadow")
    assert code == 1 and "uninstall that package" in err


def test_unknown_hand_lists_valid_ones(capsys, home):
    code, _, err = run_cli(capsys, "embodiment", "show", "nohand")
    assert code == 1 and "unknown hand 'nohand'" in err and "allegro, shadow" in err


# Each bad input: (edit of the Allegro YAML text, expected key path, expected message fragment).
BAD_YAMLS = {
    "missing_field": (lambda t: re.sub(r"^palm_link: .*\n", "", t, flags=re.M), "palm_link", "required field is missing"),
    "unknown_key": (lambda t: t.replace("palm_link: palm_link", "palm_link: palm_link\npalm_colour: red"), "palm_colour", "unknown key; allowed here"),
    "unknown_link": (lambda t: t.replace("links: [link_8.0, link_9.0, link_10.0]", "links: [link_8.0, link_99.0, link_10.0]"), "links.1", "link 'link_99.0' is not in the URDF"),
    "non_unit_palm": (lambda t: t.replace("palm_direction: [1, 0, 0]", "palm_direction: [1, 1, 0]"), "palm_direction", "must be a unit vector"),
    "zero_palm": (lambda t: t.replace("palm_direction: [1, 0, 0]", "palm_direction: [0, 0, 0]"), "palm_direction", "must be a unit vector"),
    "flipped_palm": (lambda t: t.replace("palm_direction: [1, 0, 0]", "palm_direction: [-1, 0, 0]"), "palm_direction", "must point out of the palm"),
    "zone_out_of_range": (lambda t: t.replace("  - id: 16\n", "  - id: 23\n"), "id", "less than or equal to 22"),
    "missing_urdf": (lambda t: t.replace("urdf: allegro_hand_right.urdf", "urdf: nothere.urdf"), "urdf", "URDF file not found"),
    "escaping_urdf": (lambda t: t.replace("urdf: allegro_hand_right.urdf", "urdf: ../allegro_hand_right.urdf"), "urdf", "leaves the YAML's folder"),
    "malformed": (lambda t: t.replace("joints: [", "joints: [[", 1), "", "malformed YAML"),
    "pose_outside_limits": (lambda t: t.replace("    joint_1.0: 0.4\n", "    joint_1.0: 2.4\n", 1), "poses.canonical.joint_1.0", "outside the joint limits"),
    "wrong_schema_version": (lambda t: t.replace("schema_version: 1", "schema_version: 7"), "schema_version", "this SDK reads schema_version: 1"),
    "wrong_finger_direction": (lambda t: t.replace("finger_direction: [0, 0, 1]", "finger_direction: [0, 1, 0]"),
                               "pose_sampling.finger_direction", "disagrees with the hand: its fingers point along"),
    "zero_contact_force": (lambda t: t.replace("squeeze: {distance_m: 0.01,", "squeeze: {contact_force_n: 0, distance_m: 0.01,"),
                           "contact_force_n", "greater than 0"),
}


@pytest.mark.parametrize("case", sorted(BAD_YAMLS))
@pytest.mark.parametrize("command", ["validate", "add"])
def test_bad_yaml_is_refused_with_line_and_key(capsys, home, tmp_path, case, command):
    edit, key, fragment = BAD_YAMLS[case]
    yaml_path = copy_builtin("allegro", tmp_path / "bad")
    text = yaml_path.read_text().replace("name: allegro", "name: badhand")
    yaml_path.write_text(edit(text))
    code, out, err = run_cli(capsys, "embodiment", command, str(yaml_path))
    assert code == 1, out
    assert fragment in err
    # `file:line  key  message`
    m = re.search(re.escape(str(yaml_path)) + r":(\d+)\s+(\S+)\s+", err)
    assert m, err
    if key:
        assert m.group(2).endswith(key), err
    assert not (local_hands_dir() / "badhand").exists()


def test_spec_hash_ignores_synthesis_only_settings(tmp_path):
    """Energy weights, pose sampling and squeeze do not touch the workspace or the network, so
    retuning them keeps the shipped checkpoint valid; a change the network sees does not."""
    import shutil

    from cotograsp_sdk.embodiment.loading import load_embodiment
    from cotograsp_sdk.plugins.registry import get_embodiment

    src = get_embodiment("allegro").spec_path.parent
    dst = tmp_path / "allegro"
    shutil.copytree(src, dst, ignore=shutil.ignore_patterns("__pycache__"))
    yaml_path = dst / "embodiment.yaml"
    text = yaml_path.read_text()
    base = load_embodiment(yaml_path).spec_hash
    assert base == get_embodiment("allegro").spec_hash
    tuned = text.replace("rep: 1.0}", "rep: 0.5}").replace("approach_distance_m: 0.10", "approach_distance_m: 0.12")
    assert tuned != text
    yaml_path.write_text(tuned)
    assert load_embodiment(yaml_path).spec_hash == base
    yaml_path.write_text(text.replace("min_distance_m: 0.002", "min_distance_m: 0.003"))  # workspace sampling reads it
    assert load_embodiment(yaml_path).spec_hash != base
