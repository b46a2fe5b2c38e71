"""`coto embodiment new URDF`: the proposed YAML for URDFs whose answers are known (the
shipped hands' own URDFs, renamed), and its refusals."""

from __future__ import annotations

import shutil

import numpy as np
import pytest
import yaml

from cotograsp_sdk.plugins.registry import get_registry
from helpers import run_cli


@pytest.fixture
def home(tmp_path, monkeypatch):
    monkeypatch.setenv("COTO_HOME", str(tmp_path / "home"))
    return tmp_path / "home"


def _urdf_copy(hand: str, dest):
    dest.mkdir(parents=True)
    src = get_registry().get(hand).urdf_path
    return shutil.copy(src, dest / src.name)


def _zones(spec: dict) -> dict[int, set[str]]:
    out: dict[int, set[str]] = {}
    for z in spec["zones"]:
        out.setdefault(z["id"], set()).update(z["links"])
    return out


def test_new_proposes_a_valid_allegro_with_its_frames_fingers_and_no_little_finger(capsys, home, tmp_path):
    urdf = _urdf_copy("allegro", tmp_path / "hand")
    code, out, err = run_cli(capsys, "embodiment", "new", str(urdf), "--name", "myallegro")
    assert code == 0, err
    spec = yaml.safe_load((tmp_path / "hand" / "embodiment.yaml").read_text())
    assert spec["palm_link"] == "palm_link" and spec["name"] == "myallegro"
    # the shipped YAML: palm normal +x, fingers +z (README of the plugin)
    np.testing.assert_allclose(spec["palm_direction"], [1, 0, 0], atol=0.05)
    np.testing.assert_allclose(spec["pose_sampling"]["finger_direction"], [0, 0, 1], atol=0.05)
    zones = _zones(spec)
    assert "link_1.0" in zones[8] and "link_3.0" in zones[11]  # index: the joint_0-3 chain, at +y next to the thumb
    assert "link_15.0" in zones[22] and "link_11.0" in zones[17]
    assert 18 not in zones and 19 not in zones
    assert len(spec["joints"]) == 16 and spec["poses"]["canonical"]["joint_1.0"] > 0.3  # flexion towards its far limit
    assert "validates: 20 zones" in out
    assert (tmp_path / "hand" / "embodiment.zones.png").read_bytes()[:4] == b"\x89PNG"
    code, _, err = run_cli(capsys, "embodiment", "add", str(tmp_path / "hand" / "embodiment.yaml"))
    assert code == 0, err


def test_new_proposes_shadow_with_palm_minus_y_and_five_fingers(capsys, home, tmp_path):
    urdf = _urdf_copy("shadow", tmp_path / "hand")
    code, out, err = run_cli(capsys, "embodiment", "new", str(urdf), "--out", str(tmp_path / "hand" / "s.yaml"), "--no-render")
    assert code == 0, err
    spec = yaml.safe_load((tmp_path / "hand" / "s.yaml").read_text())
    assert spec["name"] == "shadow_hand_right" and spec["palm_link"] == "palm"
    np.testing.assert_allclose(spec["palm_direction"], [0, -1, 0], atol=0.05)
    zones = _zones(spec)
    assert zones[19] == {"lfdistal"} and "ffdistal" in zones[10] and zones[22] == {"thdistal"}
    assert set(zones) == set(range(1, 23))


def test_new_refuses_to_overwrite_and_explains_a_urdf_without_fingers(capsys, home, tmp_path):
    urdf = _urdf_copy("allegro", tmp_path / "hand")
    (tmp_path / "hand" / "embodiment.yaml").write_text("mine\n")
    code, _, err = run_cli(capsys, "embodiment", "new", str(urdf))
    assert code != 0 and "exists; pass --force" in err
    assert (tmp_path / "hand" / "embodiment.yaml").read_text() == "mine\n"
    arm = tmp_path / "arm" / "arm.urdf"
    arm.parent.mkdir()
    arm.write_text("""<robot name="arm"><link name="a"><collision><geometry><box size="0.1 0.1 0.1"/></geometry></collision></link>
<link name="b"><collision><geometry><box size="0.1 0.1 0.1"/></geometry></collision></link>
<joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>""")
    code, _, err = run_cli(capsys, "embodiment", "new", str(arm))
    assert code != 0 and "no link has two or more branches with movable joints" in err
    code, _, err = run_cli(capsys, "embodiment", "new", str(tmp_path / "missing.urdf"))
    assert code != 0 and "URDF not found" in err


def test_new_keeps_a_proposal_that_does_not_validate_and_says_what_to_edit(capsys, home, tmp_path):
    """The Allegro URDF with every joint's range cut to 0..0.01 rad: a YAML can be proposed, but
    its fingers cannot curl, so validation fails: exit 1, the YAML kept for the user to edit,
    and the validator's `file:line key message` in the output."""
    import re

    urdf = _urdf_copy("allegro", tmp_path / "hand")
    text = open(urdf).read()
    stiff = re.sub(r'<limit([^>]*?)lower="[^"]*"([^>]*?)upper="[^"]*"', r'<limit\1lower="0.0"\2upper="0.01"', text)
    assert stiff.count('upper="0.01"') == 16
    open(urdf, "w").write(stiff)
    code, out, err = run_cli(capsys, "embodiment", "new", str(urdf), "--name", "stiff", "--no-render")
    yaml_path = tmp_path / "hand" / "embodiment.yaml"
    assert code == 1 and "wrote" in out
    assert "does not validate yet" in err and f"{yaml_path}:" in err and "palm_direction" in err and "need > 3 mm" in err
    assert yaml.safe_load(yaml_path.read_text())["name"] == "stiff"
    assert not yaml_path.with_suffix(".zones.png").exists()


def _star_urdf(path, branches: int, with_geometry: int | None = None, lower: float = 0.0) -> None:
    """A palm box with `branches` one-joint fingers (limits lower..1.5 rad); only the first
    `with_geometry` have shapes."""
    box = '<collision><geometry><box size="0.02 0.02 0.02"/></geometry></collision>'
    links = [f'<link name="palm">{box}</link>']
    joints = []
    for i in range(branches):
        shape = box if with_geometry is None or i < with_geometry else ""
        links.append(f'<link name="f{i}">{shape}</link>')
        joints.append(f'<joint name="j{i}" type="revolute"><parent link="palm"/><child link="f{i}"/>'
                      f'<origin xyz="{0.02 * i} 0 0.05"/><axis xyz="1 0 0"/>'
                      f'<limit lower="{lower}" upper="1.5" effort="1" velocity="1"/></joint>')
    path.write_text(f'<robot name="star">{"".join(links)}{"".join(joints)}</robot>')


def test_new_names_what_it_cannot_propose(capsys, home, tmp_path):
    (tmp_path / "h").mkdir()
    six = tmp_path / "h" / "six.urdf"
    _star_urdf(six, 6)
    code, _, err = run_cli(capsys, "embodiment", "new", str(six))
    assert code != 0 and "6 branches leave 'palm'; the taxonomy has 5 fingers" in err
    bare = tmp_path / "h" / "bare.urdf"
    _star_urdf(bare, 3, with_geometry=1)
    code, _, err = run_cli(capsys, "embodiment", "new", str(bare))
    assert code != 0 and "1 finger(s) with collision geometry under 'palm'; need 2 or more" in err
    symmetric = tmp_path / "h" / "symmetric.urdf"  # no joint flexes to one side: no palm side to find
    _star_urdf(symmetric, 4, lower=-1.5)
    code, _, err = run_cli(capsys, "embodiment", "new", str(symmetric))
    assert code != 0 and "cannot propose palm_direction: the geometry gives no direction; write it by hand" in err
    assert not (tmp_path / "h" / "embodiment.yaml").exists()
    urdf = _urdf_copy("allegro", tmp_path / "hand")
    (tmp_path / "elsewhere").mkdir()
    code, _, err = run_cli(capsys, "embodiment", "new", str(urdf), "--out", str(tmp_path / "elsewhere" / "x.yaml"))
    assert code != 0 and "the YAML must be written in the URDF's folder or above it" in err
    assert not (tmp_path / "elsewhere" / "x.yaml").exists()
