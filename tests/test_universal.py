"""The universal contact network (network/universal.py): the canonical hand frame, tokens
known by their coordinates only, training across hands, use by a hand it was not trained
for, and fine-tuning from it."""

from __future__ import annotations

import json

import pytest
import torch

from cotograsp_sdk.hand import load_hand
from cotograsp_sdk.handprint.workspace import WorkspaceParams
from cotograsp_sdk.network.checkpoint import load_model, read_meta
from cotograsp_sdk.network.config import NetworkConfig, preset
from cotograsp_sdk.network.inference import ContactPredictor
from cotograsp_sdk.network.model import ContactTopologyNet
from cotograsp_sdk.network.train import train
from cotograsp_sdk.network.universal import HandFrame
from cotograsp_sdk.errors import CotoError
from cotograsp_sdk.ops.aligned_distance import aligned_distance

TINY_UNIVERSAL = preset("tiny", canonical_frame=True, learning_rate=3e-3)
#: Hand configurations the tests' workspaces are built from (a few seconds, not a minute).
WORKSPACE_CONFIGS = 400


@pytest.fixture(scope="module")
def hands():
    return load_hand("allegro"), load_hand("shadow")


def test_the_canonical_frame_puts_every_hand_the_same_way_round(hands):
    """x out of the palm, z along the fingers, y to the thumb's side, for both shipped hands
    (Allegro writes its palm face as +x, Shadow as -y); a rigid change, so aligned distances
    (what the training geometry stores) are kept."""
    for hand in hands:
        q = hand.model.pose("straight")[None]
        H = hand.handprint.at(hand.model, q)[0]
        ws = hand.workspace(WorkspaceParams(num_points=256, num_configs=WORKSPACE_CONFIGS)).points
        frame = HandFrame.of_hand(hand, ws)
        torch.testing.assert_close(frame.R @ frame.R.T, torch.eye(3), atol=1e-6, rtol=0)
        assert torch.det(frame.R) > 0.999
        torch.testing.assert_close(frame.positions(ws).mean(0), torch.zeros(3), atol=1e-5, rtol=0)
        palm = torch.tensor(hand.spec.palm_direction, dtype=torch.float32)
        torch.testing.assert_close(frame.R @ palm, torch.tensor([1.0, 0, 0]), atol=1e-6, rtol=0)
        Hc = frame.points(H)
        zone = hand.handprint.zone
        centre = lambda pts, part: pts[torch.isin(zone, torch.tensor(part))][:, :3].mean(0)  # noqa: E731
        fingers, thumb, palm_zone = [10, 11, 14, 15], [22], [1]
        along = centre(Hc, fingers) - centre(Hc, palm_zone)
        assert along[2] > 0.05, f"{hand.name}: fingertips not along +z: {along}"
        assert centre(Hc, thumb)[1] > centre(Hc, palm_zone)[1], f"{hand.name}: thumb not on +y"
        D = aligned_distance(H[:64, :3], H[:64, 3:], ws[:100])
        Dc = aligned_distance(Hc[:64, :3], Hc[:64, 3:], frame.positions(ws[:100]))
        # Equal but where float rounding moves a point across a side boundary (1 of 6400 here).
        assert ((D - Dc).abs() < 1e-5).float().mean() > 0.999


def test_a_canonical_frame_network_knows_a_point_by_its_coordinates_not_its_index():
    """Reorder the workspace's patches: the universal network's labels follow the points; a
    per-hand network (index positions) gives other labels."""
    torch.manual_seed(0)
    W, P = 64, 4
    points = torch.cat([torch.randn(2, 256, 3) * 0.03, torch.nn.functional.normalize(torch.randn(2, 256, 3), dim=-1)], -1)
    workspace = torch.randn(W, 3) * 0.04
    order = torch.randperm(W // P)
    moved = workspace.view(W // P, P, 3)[order].reshape(W, 3)
    slots, z = torch.tensor([2, 20]), torch.randn(2, preset("tiny").latent_dim)
    outputs = {}
    for canonical in (True, False):
        cfg = preset("tiny", num_workspace_points=W, patch_size=P, canonical_frame=canonical)
        torch.manual_seed(1)
        model = ContactTopologyNet(cfg).eval()
        with torch.no_grad():
            a = model.decode(model.encode(points, slots, workspace), z)
            b = model.decode(model.encode(points, slots, moved), z)
        outputs[canonical] = (a.view(2, W // P, P, -1)[:, order].reshape(a.shape), b)
    torch.testing.assert_close(*outputs[True], atol=1e-4, rtol=1e-4)
    assert not torch.allclose(*outputs[False], atol=1e-3)


def test_universal_training_across_hands_then_any_hand_uses_it_and_fine_tunes_it(hands, tmp_path):
    allegro, shadow = hands
    kw = dict(num_train_configs=64, num_val_configs=8, progress=False, store_samples=512, store_root=tmp_path / "store",
              workspace_configs=WORKSPACE_CONFIGS)
    last = train([allegro, shadow], TINY_UNIVERSAL, tmp_path / "universal", steps=40, eval_every=20, **kw)
    rows = [json.loads(r) for r in (tmp_path / "universal" / "train_log.jsonl").read_text().splitlines()]
    assert rows[1]["ce"] < rows[0]["ce"]
    assert set(last["per_hand"]) == {"allegro", "shadow"}
    weights = tmp_path / "universal" / "model.safetensors"
    meta = read_meta(weights)
    assert meta["hand"] == "universal" and set(meta["hands"]) == {"allegro", "shadow"}
    assert not (tmp_path / "universal" / "workspace.npy").exists()  # each hand brings its own
    # A per-hand network may not be trained for several hands.
    with pytest.raises(CotoError, match="canonical hand frame"):
        train([allegro, shadow], preset("tiny"), tmp_path / "bad", steps=1, **kw)

    # Any hand loads it, and it predicts on that hand's own workspace.
    for hand in hands:
        load_model(weights, hand.name, "another-spec", 23)
        pred = ContactPredictor(hand, weights)
        assert pred.frame is not None and pred.workspace.shape == (TINY_UNIVERSAL.num_workspace_points, 3)
        sphere = torch.nn.functional.normalize(torch.randn(400, 3), dim=-1)
        out = pred.predict(sphere * 0.03 + pred.workspace.mean(0), sphere, ["M3"], num_samples=2)
        assert out.labels.shape == (1, 2, TINY_UNIVERSAL.num_workspace_points)
        assert set(out.labels.unique().tolist()) <= {0, *hand.spec.zone_ids()}

    # Fine-tuning from it: the hand's own checkpoint, with the universal network's config.
    cfg = NetworkConfig.from_dict(meta["config"])
    train(allegro, cfg, tmp_path / "tuned", steps=45, eval_every=45, init_from=weights, **kw)
    tuned = read_meta(tmp_path / "tuned" / "model.safetensors")
    assert tuned["hand"] == "allegro" and tuned["initialised_from"]["hand"] == "universal"
    model, _ = load_model(tmp_path / "tuned" / "model.safetensors", "allegro", allegro.embodiment.spec_hash, 23)
    assert model.cfg.canonical_frame
    with pytest.raises(CotoError, match="trained for hand 'allegro'"):
        load_model(tmp_path / "tuned" / "model.safetensors", "shadow", shadow.embodiment.spec_hash, 23)


def test_coto_train_refuses_bad_universal_arguments_naming_them(capsys, tmp_path):
    from helpers import run_cli

    code, _, err = run_cli(capsys, "train", "--hand", "allegro", "--from", str(tmp_path / "none.safetensors"))
    assert code == 1 and f"--from {tmp_path / 'none.safetensors'}: no checkpoint at" in err
    code, _, err = run_cli(capsys, "train", "--hand", "allegro,my.yaml", "--variants", "1")
    assert code == 1 and "--variants: name installed hands in --hand" in err
    code, _, err = run_cli(capsys, "train", "--hand", " , ")
    assert code == 1 and "name a hand, or several separated by commas" in err


def test_a_missing_universal_network_is_named_with_what_to_use_instead(capsys, tmp_path, monkeypatch):
    """Where the universal checkpoint is not installed, `coto grasp --network universal` says so
    and points back to the hand's own network, exit 1."""
    from helpers import run_cli

    from cotograsp_sdk.network import universal

    missing = tmp_path / "universal" / "model.safetensors"
    monkeypatch.setattr(universal, "UNIVERSAL_WEIGHTS", missing)
    code, _, err = run_cli(capsys, "grasp", "--hand", "allegro", "--topology", "M3", "--network", "universal",
                           "--num", "1", "--out", str(tmp_path / "g.json"))
    assert code == 1
    assert f"the universal network is not installed ({missing}); use the hand's own network (--network hand)" in err
    assert not (tmp_path / "g.json").exists()
