"""The typed grasp record and grasp file: frames, q(hand), version-1 files, and one clear
message (exit 1, no traceback) for every malformed file."""

from __future__ import annotations

import copy
import json

import numpy as np
import pytest

from cotograsp_sdk.errors import CotoError
from cotograsp_sdk.grasp_file import check_for_hand, read_grasp_file, write_grasp_file
from cotograsp_sdk.hand import load_hand
from cotograsp_sdk.record import GraspRecord, parse_records
from helpers import run_cli


@pytest.fixture(scope="module")
def allegro():
    return load_hand("allegro")


def _file(hand, **grasp_fields) -> dict:
    T = np.eye(4)
    T[:3, 3] = [0.1, 0.02, 0.03]
    g = {"requested_topology": "M3", "T_palm_objectfile": T.tolist(), "joints": hand.model.joint_dict(hand.model.pose("canonical"))}
    g.update(grasp_fields)
    return {"format": "cotograsp-grasps", "format_version": 2, "hand": hand.name,
            "object": {"path": "mug.obj", "scale": 1.0}, "grasps": [g]}


def test_record_names_its_frames_and_gives_q(allegro):
    g = GraspRecord.model_validate(_file(allegro)["grasps"][0])
    q = g.q(allegro)
    assert q.shape == (allegro.model.dof,) and np.allclose(q, allegro.model.pose("canonical").numpy())
    assert np.allclose(g.q(allegro, "squeezed_joints"), q)  # absent: the grasp's joints

    class Obj:  # what T_palm_objectcentred needs of a GraspObject
        T_original_centred = np.diag([1.0, 1.0, 1.0, 1.0])
        T_original_centred[:3, 3] = [0.0, 0.0, 0.05]

    T = g.T_palm_objectcentred(Obj)
    assert np.allclose(T[:3, 3], [0.1, 0.02, 0.08])


def test_round_trip_and_version_1(tmp_path, allegro):
    path = tmp_path / "g.json"
    data = _file(allegro)
    path.write_text(json.dumps(data))
    f = read_grasp_file(path, allegro)
    write_grasp_file(tmp_path / "h.json", f)
    assert read_grasp_file(tmp_path / "h.json", allegro) == f
    v1 = copy.deepcopy(data)
    v1["format_version"] = 1
    v1["grasps"][0]["T_palm_object"] = v1["grasps"][0].pop("T_palm_objectfile")
    path.write_text(json.dumps(v1))
    assert read_grasp_file(path, allegro).grasps[0].T_palm_objectfile == data["grasps"][0]["T_palm_objectfile"]


def _mutate(data, path, value):
    d = copy.deepcopy(data)
    node = d
    for k in path[:-1]:
        node = node[k]
    if value is KeyError:
        del node[path[-1]]
    else:
        node[path[-1]] = value
    return d


#: (what is wrong, where in the file, the new value, the message fragment). KeyError deletes the key.
MALFORMED = [
    ("a string matrix", ("grasps", 0, "T_palm_objectfile"), "eye(4)", "grasps[0].T_palm_objectfile: must be a list (got 'eye(4)')"),
    ("grasps is a number", ("grasps",), 5, "grasps: must be a list (got 5)"),
    ("a joint as a string", ("grasps", 0, "joints", "joint_4.0"), "0.1", "grasps[0].joints.joint_4.0: not a number (got '0.1')"),
    ("joints as a list", ("grasps", 0, "joints"), [0.1, 0.2], "grasps[0].joints: must be an object of name: value (got list)"),
    ("a missing joint", ("grasps", 0, "joints", "joint_4.0"), KeyError, "grasps[0].joints: missing 'joint_4.0'"),
    ("object null", ("object",), None, "object: must be an object"),
    ("NaN in the matrix", ("grasps", 0, "T_palm_objectfile", 0, 3), float("nan"), "grasps[0].T_palm_objectfile[0][3]: NaN; a finite number is needed"),
    ("not a rotation", ("grasps", 0, "T_palm_objectfile", 0, 0), 2.0, "grasps[0].T_palm_objectfile: the upper-left 3x3 block is not a rotation"),
    ("a 3x4 matrix", ("grasps", 0, "T_palm_objectfile"), [[1, 0, 0, 0]] * 3, "grasps[0].T_palm_objectfile: wrong length"),
    ("no requested topology", ("grasps", 0, "requested_topology"), KeyError, "grasps[0].requested_topology: missing"),
    ("a typo'd key", ("grasps", 0, "jionts"), {}, "grasps[0].jionts: unknown key"),
    ("another hand's joints", ("grasps", 0, "joints", "FFJ1"), 0.1, "grasps[0].joints: unknown 'FFJ1' (hand allegro has"),
    ("a joint past its limit", ("grasps", 0, "joints", "joint_1.0"), 9.0, "grasps[0].joints.joint_1.0: 9.0 rad is outside the joint limits"),
    ("made for another hand", ("hand",), "shadow", "made for hand shadow, not allegro"),
    ("a negative scale", ("object", "scale"), -1.0, "object.scale: Input should be greater than 0"),
    ("format version 7", ("format_version",), 7, "format_version 7; this SDK reads 1, 2"),
    ("no format", ("format",), KeyError, 'missing "format": "cotograsp-grasps"'),
    ("infinite penetration", ("grasps", 0, "max_penetration_mm"), float("inf"), "grasps[0].max_penetration_mm: infinite"),
    ("simulation outcome without success", ("grasps", 0, "simulation"), {"strict": {"reason": "held"}},
     "grasps[0].simulation.strict.success: missing"),
]


@pytest.mark.parametrize("what,where,value,fragment", MALFORMED, ids=[m[0] for m in MALFORMED])
def test_malformed_grasp_file_gives_one_message(tmp_path, allegro, what, where, value, fragment):
    path = tmp_path / "g.json"
    path.write_text(json.dumps(_mutate(_file(allegro), where, value)))
    with pytest.raises(CotoError) as err:
        f = read_grasp_file(path)
        check_for_hand(f, allegro, f"grasp file {path}")
    assert str(err.value).startswith(f"grasp file {path}: ") and fragment in str(err.value), str(err.value)


@pytest.mark.parametrize("command", ["simulate", "classify"])
def test_cli_reports_malformed_files_with_exit_1(capsys, tmp_path, allegro, command):
    path = tmp_path / "g.json"
    path.write_text(json.dumps(_mutate(_file(allegro), ("grasps", 0, "joints", "joint_4.0"), KeyError)))
    code, _, err = run_cli(capsys, command, str(path))
    assert code == 1 and "grasps[0].joints: missing 'joint_4.0'" in err and "Traceback" not in err
    path.write_text("[1, 2")
    code, _, err = run_cli(capsys, command, str(path))
    assert code == 1 and "not valid JSON" in err


def test_parse_records_names_the_unit_and_index():
    with pytest.raises(CotoError, match=r"cell x: grasps\[1\]\.requested_topology: missing"):
        parse_records([_file(load_hand("allegro"))["grasps"][0], {"T_palm_objectfile": np.eye(4).tolist(), "joints": {}}], "cell x")
