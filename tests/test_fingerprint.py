"""Hands the network cannot tell apart share a checkpoint (handprint/fingerprint.py): a
renamed copy of a shipped hand uses the shipped network and workspace; a changed joint
limit or a moved zone does not."""

from __future__ import annotations

import copy

import pytest
import torch

from cotograsp_sdk.embodiment.loading import load_embodiment
from cotograsp_sdk.errors import CotoError
from cotograsp_sdk.hand import Hand, load_hand
from cotograsp_sdk.handprint.fingerprint import SAME_ZONE_CENTRE_M, fingerprint, same_surface
from cotograsp_sdk.network.inference import ContactPredictor
from cotograsp_sdk.plugins.registry import get_registry
from helpers import copy_builtin, run_cli


@pytest.fixture
def home(tmp_path, monkeypatch):
    monkeypatch.setenv("COTO_HOME", str(tmp_path / "home"))
    get_registry(refresh=True)  # forget hands an earlier test's home held
    yield tmp_path / "home"
    get_registry(refresh=True)


def _renamed_allegro(tmp_path, limit_change: float = 0.0):
    """The shipped Allegro under other names (hand and palm link), without its checkpoint line."""
    yaml_path = copy_builtin("allegro", tmp_path / "copy")
    urdf = yaml_path.parent / "allegro_hand_right.urdf"
    urdf.write_text(urdf.read_text().replace("palm_link", "palm_base"))
    if limit_change:
        urdf.write_text(urdf.read_text().replace('lower="-0.196"', f'lower="{-0.196 + limit_change}"', 1))
    text = yaml_path.read_text().replace("palm_link", "palm_base").replace("\npalm_base:", "\npalm_link:")
    text = text.replace("name: allegro", "name: mycopy")
    yaml_path.write_text("\n".join(line for line in text.splitlines() if not line.startswith("checkpoint:")) + "\n")
    return yaml_path


def test_a_renamed_copy_of_a_shipped_hand_uses_its_network(capsys, home, tmp_path):
    code, out, err = run_cli(capsys, "embodiment", "add", str(_renamed_allegro(tmp_path)))
    assert code == 0, err
    assert "trained for hand 'allegro'" in out  # the network statement
    shipped, copy_hand = load_hand("allegro"), Hand(get_registry(refresh=True).get("mycopy"))
    assert copy_hand.embodiment.checkpoint_path is None and copy_hand.embodiment.spec_hash != shipped.embodiment.spec_hash
    a, b = ContactPredictor(shipped), ContactPredictor(copy_hand)
    assert b.weights_path == a.weights_path and torch.equal(a.workspace, b.workspace)
    pts = torch.rand(600, 3) * 0.06 + torch.tensor([0.04, 0.0, 0.05])
    normals = torch.nn.functional.normalize(torch.randn(600, 3), dim=-1)
    pa = a.predict(pts, normals, ["M3"], 2, torch.Generator().manual_seed(0))
    pb = b.predict(pts, normals, ["M3"], 2, torch.Generator().manual_seed(0))
    assert torch.equal(pa.labels, pb.labels)


def test_a_changed_joint_limit_gets_no_shared_network_but_the_universal_one(home, tmp_path, monkeypatch):
    from cotograsp_cli.embodiment import network_statement
    from cotograsp_sdk.network import universal

    hand = Hand(load_embodiment(_renamed_allegro(tmp_path, limit_change=0.05)))
    assert network_statement(hand).startswith("the universal network")
    assert ContactPredictor(hand).weights_path == universal.UNIVERSAL_WEIGHTS
    # Without the universal network installed, nothing: the statement says what to do.
    monkeypatch.setattr(universal, "UNIVERSAL_WEIGHTS", tmp_path / "absent" / "model.safetensors")
    assert network_statement(hand).startswith("none yet")
    with pytest.raises(CotoError, match="has no checkpoint of its own and shares none"):
        ContactPredictor(hand)


def test_same_surface_tolerances():
    f = fingerprint(load_hand("allegro"))
    assert same_surface(f, copy.deepcopy(f)) and not same_surface(f, None)
    near, far = copy.deepcopy(f), copy.deepcopy(f)
    near["canonical"]["22"] = [c + 0.2 * SAME_ZONE_CENTRE_M for c in near["canonical"]["22"]]
    far["canonical"]["22"] = [c + 2 * SAME_ZONE_CENTRE_M for c in far["canonical"]["22"]]
    assert same_surface(f, near) and not same_surface(f, far)
    fewer = copy.deepcopy(f)
    del fewer["zones"]["22"]
    assert not same_surface(f, fewer)
