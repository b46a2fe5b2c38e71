"""The run engine's inputs that are not grasps: manifests and checkpoints, damaged or
mistyped, each with one message (exit 1). Runs themselves are tested through `coto dataset`
and `coto bench` (test_dataset.py, test_bench.py)."""

from __future__ import annotations

import json
import shutil

import pytest

from cotograsp_sdk.engine.execute import RESULT_FORMAT
from cotograsp_sdk.engine.manifest import Manifest, read_results
from cotograsp_sdk.engine.unit import WorkUnit
from cotograsp_sdk.errors import CotoError
from cotograsp_sdk.kinematics.hand_model import CONTINUOUS_JOINT_RANGE_RAD, joint_range

UNIT = WorkUnit("allegro", "ball", "ball.stl", None, None, "M3", 1, 0)


@pytest.mark.parametrize("text", ["{", '{"format": "cotograsp-run/1", "units": []}',
                                  '{"format": "cotograsp-run/1", "units": {"a": 3}}', "[]", "\x00\xff"])
def test_damaged_manifest_is_rebuilt_from_the_unit_files(tmp_path, text, capsys):
    (tmp_path / UNIT.relpath).parent.mkdir(parents=True)
    result = {"format": RESULT_FORMAT, "unit": UNIT.to_dict(), "status": "done", "grasps": [{}, {}]}
    (tmp_path / UNIT.relpath).write_text(json.dumps(result))
    (tmp_path / "manifest.json").write_text(text)
    m = Manifest(tmp_path, "dataset", {"per": 1}, [UNIT])
    assert m.recovered == 1 and m.is_finished(UNIT) and m.entry(UNIT)["grasps"] == 2
    assert (tmp_path / "manifest.json.damaged").read_text() == text
    assert "rebuilt it from the 1 finished unit files" in capsys.readouterr().err
    m.save()
    assert read_results(tmp_path) == [result]
    (tmp_path / "manifest.json").write_text("{")
    with pytest.raises(CotoError, match="rerun the command that made it"):  # the loader does not write: it says how
        read_results(tmp_path)


def test_manifest_of_other_parameters_or_kind_needs_a_new_folder(tmp_path):
    Manifest(tmp_path, "dataset", {"per": 1}, [UNIT]).save()
    with pytest.raises(CotoError, match="made with other parameters"):
        Manifest(tmp_path, "dataset", {"per": 2}, [UNIT])
    with pytest.raises(CotoError, match="holds a dataset run"):
        Manifest(tmp_path, "bench", {"per": 1}, [UNIT])


def test_results_need_a_matching_checksum(tmp_path):
    m = Manifest(tmp_path, "dataset", {"per": 1}, [UNIT])
    (tmp_path / UNIT.relpath).parent.mkdir(parents=True)
    (tmp_path / UNIT.relpath).write_text(json.dumps({"unit": UNIT.to_dict(), "grasps": []}))
    m.update(UNIT, status="done", sha256="0" * 64)
    m.save()
    assert read_results(tmp_path) == []  # a file whose checksum does not match is not a result
    with pytest.raises(CotoError, match="no manifest.json"):
        read_results(tmp_path / "nothing")


@pytest.fixture(scope="module")
def shipped_checkpoint():
    from cotograsp_sdk.plugins.registry import get_registry

    return get_registry().get("allegro").checkpoint_path


@pytest.mark.parametrize("record,fragment", [
    ('{"config": {', "model.json: not valid JSON"),
    ('{"hand": "allegro"}', 'no "config" object'),
    (None, "unknown keys ['num_heads']"),
])
def test_damaged_checkpoint_record(tmp_path, shipped_checkpoint, record, fragment):
    from cotograsp_sdk.hand import load_hand
    from cotograsp_sdk.network.inference import ContactPredictor

    shutil.copy(shipped_checkpoint, tmp_path / "model.safetensors")
    meta = json.loads(shipped_checkpoint.with_name("model.json").read_text())
    if record is None:
        meta["config"]["num_heads"] = 4
        record = json.dumps(meta)
    (tmp_path / "model.json").write_text(record)
    with pytest.raises(CotoError, match=fragment.replace("[", r"\[").replace("]", r"\]")):
        ContactPredictor(load_hand("allegro"), tmp_path / "model.safetensors")


def test_continuous_joint_without_limit_gets_a_full_turn():
    import yourdfpy

    free = yourdfpy.Joint(name="spin", type="continuous", parent="a", child="b", limit=None)
    assert joint_range(free) == CONTINUOUS_JOINT_RANGE_RAD
    bounded = yourdfpy.Joint(name="hinge", type="revolute", parent="a", child="b",
                             limit=yourdfpy.Limit(lower=-0.5, upper=1.5, effort=1.0, velocity=1.0))
    assert joint_range(bounded) == (-0.5, 1.5)
