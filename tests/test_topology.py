"""Templates, per-hand resolution, the one contact rule and the Tversky recogniser."""

from __future__ import annotations

import json

import numpy as np
import pytest
import torch
import trimesh

from cotograsp_sdk.errors import SpecError, UnknownNameError
from cotograsp_sdk.hand import load_hand
from cotograsp_sdk.tolerances import CONTACT_DISTANCE_M
from cotograsp_sdk.topology.recognition import Recognition, observed_zones, recognise, touching, tversky
from cotograsp_sdk.topology.templates import HandTopologies, load_templates, templates_dir
from cotograsp_sdk.zones import ZONE_IDS
from helpers import run_cli
from posed_grasps import CASES, posed_sphere

ALL_ZONES = list(ZONE_IDS)


@pytest.fixture(scope="module")
def hands():
    return {name: load_hand(name) for name in CASES}


# -- templates and resolution ----------------------------------------------------------
def test_templates_load_and_match_taxonomy():
    ts = load_templates()
    assert [t.id for t in ts] == [f"M{i}" for i in range(1, 22)]
    by = {t.id: t for t in ts}
    assert by["M3"].zones == [10, 11, 22] and by["M3"].feix == [9, 24] and not by["M3"].palm
    assert by["M21"].zones == ALL_ZONES and by["M21"].group == "power"
    assert sum(t.group == "power" for t in ts) == 10
    assert sum(t.group == "precision" for t in ts) == 6
    assert sum(t.group == "object-specific" for t in ts) == 5


def test_malformed_template_names_file_and_key(tmp_path):
    for p in templates_dir().glob("M*.yaml"):
        (tmp_path / p.name).write_text(p.read_text())
    (tmp_path / "M3.yaml").write_text((tmp_path / "M3.yaml").read_text().replace("zones: [10, 11, 22]", "zones: [10, 11, 99]"))
    with pytest.raises(SpecError) as exc:
        load_templates(tmp_path)
    assert "M3.yaml:7" in str(exc.value) and "zones.2" in str(exc.value)
    (tmp_path / "M3.yaml").write_text((tmp_path / "M3.yaml").read_text().replace("zones: [10, 11, 99]", "zones: [10, 11, 22]\ncolour: red"))
    with pytest.raises(SpecError, match="colour  unknown key"):
        load_templates(tmp_path)


def test_allegro_has_20_topologies_and_m6_is_m5():
    ht = HandTopologies([z for z in ALL_ZONES if z not in (18, 19)], "allegro")
    assert len(ht) == 20 and "M6" not in ht.ids() and ht.replaced == {"M6": "M5"}
    with pytest.raises(UnknownNameError, match="M6 equals M5 on allegro"):
        ht.get("M6")
    assert ht.get("F6").id == "M5"  # a Feix type of the dropped topology goes to its replacement


def test_names_case_and_feix():
    ht = HandTopologies(ALL_ZONES, "shadow")
    assert len(ht) == 21
    assert ht.get("m3").id == "M3" and ht.get("F24").id == "M3" and ht.get(" M21 ").id == "M21"
    with pytest.raises(UnknownNameError, match=r"unknown topology 'M99'; valid topologies for shadow: M1, M2, .*M21"):
        ht.get("M99")
    with pytest.raises(UnknownNameError, match="Feix type 34"):
        ht.get("F34")


# -- Tversky arithmetic, hand-computed ---------------------------------------------------
def test_tversky_hand_computed():
    assert tversky({10, 11, 22}, {10, 11, 22}) == 1.0
    assert tversky({10, 11, 22, 8}, {10, 11, 22}) == pytest.approx(3 / (3 + 2.0))  # one extra zone
    assert tversky({10, 22}, {10, 11, 22}) == pytest.approx(2 / (2 + 0.5))  # one missing zone
    assert tversky({1, 2}, {10, 11}) == 0.0


def test_extra_phalanx_turns_m3_into_m12():
    ht = HandTopologies(ALL_ZONES)
    assert recognise({10, 11, 22}, ht).label == "M3"
    rec = recognise({8, 10, 11, 22}, ht)  # M3: 3/5 = 0.6; M12: 4/(4 + 0.5*3) = 0.727
    assert rec.label == "M12" and rec.score == pytest.approx(4 / 5.5)


def test_ties_split_credit_and_thresholds():
    ht = HandTopologies(ALL_ZONES)
    rec = recognise({9, 11, 22}, ht)
    assert rec.label == "M2" and rec.tied == ["M2"]
    tie = Recognition("M3", 0.8, ["M3", "M12"], {})
    assert tie.credit("M3") == 0.5 and tie.credit("M12") == 0.5 and tie.credit("M4") == 0.0
    assert recognise({22}, ht).label == "none"  # fewer than 2 zones in contact
    assert recognise({1, 22}, ht).label == "unknown"  # best score below 0.5


def test_real_tie_is_reported():
    # Two toy templates {1, 2} and {2, 3}; observing {1, 2, 3} scores both 2 / (2 + 2*1) = 0.5.
    from cotograsp_sdk.topology.templates import TopologyTemplate

    a = TopologyTemplate(schema_version=1, id="M1", name="a", description="", feix=[1], zones=[1, 2], group="power", palm=True)
    b = TopologyTemplate(schema_version=1, id="M2", name="b", description="", feix=[2], zones=[2, 3], group="power", palm=True)
    ht = HandTopologies([1, 2, 3], "toy", templates=[a, b])
    rec = recognise({1, 2, 3}, ht)
    assert rec.tied == ["M1", "M2"] and rec.score == pytest.approx(0.5)


def test_touching_is_the_contact_gate_or_inside():
    d = torch.tensor([0.0, CONTACT_DISTANCE_M - 1e-4, CONTACT_DISTANCE_M + 1e-4, 0.02])
    sdf = torch.tensor([0.001, 0.004, 0.006, -0.01])  # the last point is inside, far from the sampled surface
    assert touching(d, sdf).tolist() == [True, True, False, True]


# -- recognition on real geometry --------------------------------------------------------
def _recognise_posed(hand, q, mesh):
    """The recogniser on a mesh given in the palm frame: distances to dense surface samples,
    inside by the mesh's own containment test (the rule Hand.contacts applies with an SDF)."""
    from scipy.spatial import cKDTree

    pts, _ = trimesh.sample.sample_surface(mesh, 30_000, seed=0)
    H = hand.handprint_at(q)[0].numpy()
    d, _ = cKDTree(np.asarray(pts)).query(H)
    sdf = np.where(mesh.contains(H), -1.0, 1.0)
    mask = touching(torch.tensor(d, dtype=torch.float32), torch.tensor(sdf, dtype=torch.float32))
    return recognise(observed_zones(hand.handprint.zone, mask), hand.topologies)


@pytest.mark.parametrize("hand_name,topology", [(h, m) for h, cases in CASES.items() for m in cases])
def test_posed_grasp_is_recognised(hands, hand_name, topology):
    hand = hands[hand_name]
    joints, zones = CASES[hand_name][topology]
    q, sphere = posed_sphere(hand, joints, zones)
    rec = _recognise_posed(hand, q, sphere)
    assert rec.label == topology, rec.to_dict()


def test_touching_index_phalanx_turns_allegro_m3_into_m12(hands):
    hand = hands["allegro"]
    joints, zones = CASES["allegro"]["M3"]
    q, sphere = posed_sphere(hand, joints, zones)
    assert _recognise_posed(hand, q, sphere).label == "M3"
    # A bump on the object that rests on the index finger's proximal/middle phalanges.
    H = hand.handprint.at(hand.model, q[None])[0].detach()
    phalanx = H[hand.handprint.zone == 9]
    nearest = phalanx[(phalanx[:, :3] - torch.tensor(sphere.centroid, dtype=torch.float32)).norm(dim=1).argmin()]
    bump = trimesh.creation.icosphere(subdivisions=3, radius=0.008)
    centre = nearest[:3] + nearest[3:] * (0.008 + 0.002)  # in front of the phalanx pad, 2 mm off it
    bump.apply_translation(centre.numpy())
    rec = _recognise_posed(hand, q, trimesh.util.concatenate([sphere, bump]))
    assert 9 in rec.observed and rec.label == "M12", rec.to_dict()


# -- commands ------------------------------------------------------------------------------
def test_topology_list_counts(capsys):
    for hand, n in (("allegro", 20), ("shadow", 21)):
        code, out, _ = run_cli(capsys, "topology", "list", "--hand", hand, "--json")
        assert code == 0 and len(json.loads(out)) == n
    code, out, _ = run_cli(capsys, "topology", "list", "--hand", "allegro")
    assert "20 topologies on allegro; M6 equals M5 on allegro" in out


def test_topology_show_and_render(capsys, tmp_path):
    code, out, _ = run_cli(capsys, "topology", "show", "F24", "--hand", "allegro", "--render", str(tmp_path / "m3.png"))
    assert code == 0 and "M3  thumb-index pad pinch" in out and "zone 22  thumb_distal" in out
    assert (tmp_path / "m3.png").read_bytes()[:4] == b"\x89PNG"
    code, _, err = run_cli(capsys, "topology", "show", "M6", "--hand", "allegro")
    assert code == 1 and "M6 equals M5 on allegro" in err and "M21" in err


def test_classify_grasp_file(capsys, tmp_path, hands):
    hand = hands["shadow"]
    joints, zones = CASES["shadow"]["M12"]
    q, sphere = posed_sphere(hand, joints, zones)
    # Store the object in its own frame (centred at the origin) and the pose separately.
    centre = sphere.bounding_box.centroid.copy()
    sphere.apply_translation(-centre)
    sphere.export(tmp_path / "ball.stl")
    T = np.eye(4)
    T[:3, 3] = centre
    grasps = {"format": "cotograsp-grasps", "format_version": 1, "hand": "shadow",  # a version-1 file still reads
              "object": {"path": "ball.stl", "scale": 1.0},
              "grasps": [{"requested_topology": "M12", "T_palm_object": T.tolist(), "joints": hand.model.joint_dict(q)}]}
    (tmp_path / "g.json").write_text(json.dumps(grasps))
    code, out, err = run_cli(capsys, "classify", str(tmp_path / "g.json"), "--json", "--out", str(tmp_path / "c.json"))
    assert code == 0, err
    assert json.loads(out)[0]["label"] == "M12"
    assert json.loads((tmp_path / "c.json").read_text())["grasps"][0]["recognition"]["label"] == "M12"
    (tmp_path / "bad.json").write_text("{not json")
    code, _, err = run_cli(capsys, "classify", str(tmp_path / "bad.json"))
    assert code == 1 and "not valid JSON (line 1" in err
