"""`coto grasp` end to end on real hands, objects and a real (tiny, briefly trained) network,
and every bad input of the grasp-synthesis issue. Quality is measured by the benchmark,
not here."""

from __future__ import annotations

import json

import numpy as np
import pytest
import trimesh

from cotograsp_sdk.hand import load_hand
from cotograsp_sdk.handprint.workspace import WorkspaceParams
from cotograsp_sdk.network.config import preset
from cotograsp_sdk.network.train import train
from helpers import run_cli


@pytest.fixture(scope="module")
def tiny_weights(tmp_path_factory):
    out = tmp_path_factory.mktemp("tiny-allegro")
    hand = load_hand("allegro")
    cfg = preset("tiny")
    hand.workspace(WorkspaceParams(num_points=cfg.num_workspace_points))
    # One store shard (512 samples) is plenty for 20 steps x 4; the default store (64 shards) took 2 minutes to build.
    train(hand, cfg, out, steps=20, eval_every=20, num_train_configs=64, num_val_configs=8, progress=False,
          store_samples=512, store_root=out.parent / "store")
    return out / "model.safetensors"


def test_grasp_writes_a_complete_record(capsys, tmp_path, tiny_weights):
    out = tmp_path / "g.json"
    code, stdout, err = run_cli(capsys, "grasp", "--hand", "allegro", "--topology", "F24", "--weights", str(tiny_weights),
                                "--no-label-check", "--no-force-closure", "--no-final-check", "--num", "2", "--seed", "3",
                                "--out", str(out), "--render", str(tmp_path / "g.png"), "--protocol", "cotograsp")
    assert code == 0, err
    data = json.loads(out.read_text())
    assert data["format"] == "cotograsp-grasps" and data["hand"] == "allegro" and data["requested_topology"] == "M3"
    assert data["seed"] == 3 and data["object"]["path"].endswith("mug.obj") and len(data["grasps"]) == 2
    g = data["grasps"][0]
    assert data["format_version"] == 2
    for key in ("T_palm_objectfile", "joints", "squeezed_joints", "pregrasp_joints", "T_palm_objectfile_approach", "energy",
                "checks", "resamples", "recognition", "max_penetration_mm", "engine_penetration_mm",
                "engine_self_overlap_mm", "pose_refinement_m", "simulation"):
        assert key in g, key
    assert set(g["checks"]) == {"label_check", "force_closure", "final_check", "closing_check"}
    assert isinstance(g["checks"]["closing_check"], bool) and "closing check: " in stdout  # on by default
    assert data["options"]["closing_check"] is True and data["stats"]["closing_checks"] >= 2
    assert g["pose_refinement_m"] <= 0.02 + 1e-6  # energy.POSE_REFINE_MAX_M
    sim = g["simulation"]["cotograsp"]  # --protocol: the PyBullet check ran on each grasp
    assert isinstance(sim["success"], bool) and sim["reason"] and "physics (cotograsp):" in stdout
    assert data["stats"]["final_checks"] >= 2 and data["options"]["final_check"] is False
    assert set(g["energy"]) == {"dist", "pen", "spen", "joint", "rep", "wrench", "touch"} and g["energy"]["wrench"] == 0.0  # off by default
    assert 0.0 <= g["contact_imbalance"] <= 1.0 and isinstance(g["closing_balanced"], bool)
    assert sim["closing"] == "balanced"  # the protocol's closing, recorded
    assert set(data["timings_s"]) >= {"pose_sampling", "network", "label_check", "force_closure", "optimisation"}
    hand = load_hand("allegro")
    q = np.array([g["joints"][j] for j in hand.spec.joints])
    assert (q >= hand.model.lower.numpy() - 1e-6).all() and (q <= hand.model.upper.numpy() + 1e-6).all()
    # The approach pose is the grasp pose with the palm 10 cm back along its normal.
    d = np.asarray(g["T_palm_objectfile_approach"])[:3, 3] - np.asarray(g["T_palm_objectfile"])[:3, 3]
    np.testing.assert_allclose(d, np.asarray(hand.spec.palm_direction) * 0.10, atol=1e-9)
    assert np.load(out.with_suffix(".npz"))["joints"].shape == (2, 16)
    assert (tmp_path / "g.png").read_bytes()[:4] == b"\x89PNG"
    # Reproducible with a seed.
    code, _, _ = run_cli(capsys, "grasp", "--hand", "allegro", "--topology", "M3", "--weights", str(tiny_weights),
                         "--no-label-check", "--no-force-closure", "--no-final-check", "--num", "2", "--seed", "3",
                         "--out", str(tmp_path / "h.json"))
    again = json.loads((tmp_path / "h.json").read_text())
    assert again["grasps"][0]["joints"] == g["joints"]
    # --no-closing-check: no closing simulated, the verdict null and not printed.
    code, stdout, err = run_cli(capsys, "grasp", "--hand", "allegro", "--topology", "M3", "--weights", str(tiny_weights),
                                "--no-label-check", "--no-force-closure", "--no-final-check", "--seed", "3",
                                "--no-closing-check", "--pose-budget", "2", "--out", str(tmp_path / "c.json"))
    unchecked = json.loads((tmp_path / "c.json").read_text())
    assert code == 0 and unchecked["options"]["closing_check"] is False and unchecked["stats"]["closing_checks"] == 0
    assert unchecked["grasps"][0]["checks"]["closing_check"] is None and "closing check: " not in stdout
    # The record classifies with `coto classify` (shared format).
    code, stdout, err = run_cli(capsys, "classify", str(out), "--json")
    assert code == 0 and json.loads(stdout)[0]["label"] == g["recognition"]["label"]


def test_no_grasp_found_has_its_own_exit_code(capsys, tmp_path, tiny_weights):
    code, _, err = run_cli(capsys, "grasp", "--hand", "allegro", "--topology", "M3", "--weights", str(tiny_weights),
                           "--resample-budget", "1", "--pose-budget", "1", "--out", str(tmp_path / "g.json"))
    assert code == 3 and "no M3 grasp of mug.obj found on allegro: 1 poses x 1 network samples" in err
    assert "final contact check" in err and "--no-final-check" in err  # what was tried, and what to relax
    assert not (tmp_path / "g.json").exists()


@pytest.mark.parametrize("argv,fragment", [
    (["--hand", "nohand", "--topology", "M3"], "unknown hand 'nohand'"),
    (["--hand", "allegro", "--topology", "M6"], "M6 equals M5 on allegro"),
    (["--hand", "allegro", "--topology", "M42"], "unknown topology 'M42'"),
    (["--hand", "allegro", "--topology", "M3", "--object", "/nonexistent/cup.obj"], "file not found"),
    (["--hand", "allegro", "--topology", "M3", "--out", "/proc/forbidden/g.json", "--no-label-check", "--no-force-closure"], "cannot write"),
    (["--hand", "allegro", "--topology", "M3", "--closing-min-contacts", "-1"],
     "--closing-min-contacts: -1 is not valid: Input should be greater than or equal to 0"),
    (["--hand", "allegro", "--topology", "M3", "--closing-min-contacts", "4", "--no-closing-check"],
     "--closing-min-contacts: 4 is not valid: the closing check counts the contact points, and it is off"),
])
def test_bad_grasp_input(capsys, argv, fragment, tiny_weights):
    code, _, err = run_cli(capsys, "grasp", *argv, "--weights", str(tiny_weights))
    assert code == 1 and fragment in err, err


def test_object_too_large_or_small_for_the_hand(capsys, tmp_path, tiny_weights):
    big, small = tmp_path / "big.stl", tmp_path / "small.stl"
    trimesh.creation.box(extents=(0.45, 0.3, 0.3)).export(big)
    trimesh.creation.box(extents=(0.007, 0.006, 0.006)).export(small)
    code, _, err = run_cli(capsys, "grasp", "--hand", "allegro", "--topology", "M3", "--object", str(big), "--weights", str(tiny_weights))
    assert code == 1 and "too large for hand 'allegro'" in err
    code, _, err = run_cli(capsys, "grasp", "--hand", "allegro", "--topology", "M3", "--object", str(small), "--weights", str(tiny_weights))
    assert code == 1 and "too small for hand 'allegro'" in err
