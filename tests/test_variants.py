"""Procedurally varied hands (embodiment/variants.py): a variant is a valid hand whose
fingers are as long as its draws say, whose joint ranges shrink from their lower limits, and
which may lose its outermost finger with that finger's zones."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np
import pytest
import torch

from cotograsp_sdk.embodiment.loading import load_embodiment
from cotograsp_sdk.embodiment.variants import VariantRanges, make_variant
from cotograsp_sdk.errors import CotoError
from cotograsp_sdk.hand import load_hand
from cotograsp_sdk.plugins.registry import get_embodiment


def _tip_distance(hand, link_a: str, link_b: str) -> float:
    """Distance between two links' origins at the straight pose (metres)."""
    T = hand.model.link_transforms(hand.model.pose("straight")[None])[0]
    names = hand.model.link_names
    return float(torch.linalg.norm(T[names.index(link_a), :3, 3] - T[names.index(link_b), :3, 3]))


def test_a_variant_scales_its_fingers_and_ranges_and_stays_a_valid_hand(tmp_path):
    emb = get_embodiment("allegro")
    fixed = VariantRanges(palm_scale=(1.1, 1.1), finger_scale=(1.2, 1.2), range_share=(0.5, 0.5),
                          drop_finger_probability=0.0)
    variant = load_hand(str(make_variant(emb, tmp_path / "v", "allegro-test", seed=3, ranges=fixed)))
    base = load_hand("allegro")
    # The index finger from its base to its tip: 1.1 * 1.2 as long.
    ratio = _tip_distance(variant, "link_0.0", "link_3.0_tip") / _tip_distance(base, "link_0.0", "link_3.0_tip")
    assert ratio == pytest.approx(1.32, rel=1e-3)
    lo, hi = variant.model.lower.numpy(), variant.model.upper.numpy()
    np.testing.assert_allclose(hi - lo, 0.5 * (base.model.upper - base.model.lower).numpy(), rtol=1e-4)
    for pose in ("open", "straight", "canonical"):
        q = variant.model.pose(pose).numpy()
        assert (q >= lo - 1e-6).all() and (q <= hi + 1e-6).all(), pose
    assert variant.spec.zone_ids() == base.spec.zone_ids()
    assert variant.embodiment.spec_hash != base.embodiment.spec_hash


def test_a_variant_may_lose_its_outermost_finger_and_that_fingers_zones(tmp_path):
    emb = get_embodiment("shadow")
    drop = VariantRanges(drop_finger_probability=1.0)
    path = make_variant(emb, tmp_path / "v", "shadow-test", seed=0, ranges=drop)
    spec = load_embodiment(path).spec
    assert not {18, 19} & set(spec.zone_ids())  # the little finger's zones
    assert {16, 17} <= set(spec.zone_ids())  # the ring finger stays
    urdf_links = {link.get("name") for link in ET.parse(path.with_name("shadow-test.urdf")).getroot().findall("link")}
    assert all(link in urdf_links for z in spec.zones for link in z.links)
    assert len(spec.joints) < len(emb.spec.joints)
    # Allegro has no little finger: its ring finger goes.
    spec = load_embodiment(make_variant(get_embodiment("allegro"), tmp_path / "a", "allegro-test", 0, drop)).spec
    assert not {16, 17} & set(spec.zone_ids())


def test_a_hand_with_meshes_is_refused_with_the_link_named(tmp_path):
    import shutil

    emb = get_embodiment("allegro")
    folder = tmp_path / "meshy"
    shutil.copytree(emb.folder, folder, ignore=shutil.ignore_patterns("checkpoint"))
    urdf = folder / emb.spec.urdf
    text = urdf.read_text().replace('<sphere radius="0.012"/>', '<mesh filename="tip.obj"/>', 1)
    urdf.write_text(text)
    with pytest.raises(CotoError, match="mesh geometry; variants are made of primitives"):
        make_variant(load_embodiment(folder / "embodiment.yaml"), tmp_path / "v", "x", 0)
