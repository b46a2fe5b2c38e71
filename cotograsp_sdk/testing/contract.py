"""The embodiment contract: what every hand (built-in, YAML-onboarded or third-party) must satisfy.

Tests here take the fixture `hand` (a loaded `Hand`), built from `embodiment_name`,
which the SDK's conftest parametrises over `--embodiment=...`.
"""

from __future__ import annotations

import numpy as np
import pytest
import torch

from cotograsp_sdk.zones import PALM_ZONE_IDS
from cotograsp_sdk.hand import Hand
from cotograsp_sdk.kinematics.surface import transform_points
from cotograsp_sdk.handprint.handprint import build_handprint, handprint_cache_path, load_or_build_handprint
from cotograsp_sdk.handprint.workspace import WorkspaceParams, load_or_build_workspace, workspace_cache_path
from cotograsp_sdk.onboarding import validate
from cotograsp_sdk.plugins.registry import get_embodiment

__all__ = [
    "hand",
    "test_contract_spec_is_valid",
    "test_contract_fk_shapes_and_palm_frame",
    "test_contract_fk_is_differentiable",
    "test_contract_fk_equals_pybullets_link_frames",
    "test_contract_handprint_size_zones_and_normals",
    "test_contract_handprint_points_are_fixed_material_points",
    "test_contract_cached_handprint_is_the_built_one",
    "test_contract_link_blocks_move_as_each_point_by_its_link",
    "test_contract_sliced_self_penetration_equals_every_pair_and_slice",
    "test_contract_convention_palm_direction",
    "test_contract_named_poses_are_collision_free",
    "test_contract_self_collision_detects_overlap",
    "test_contract_self_collision_skips_only_pairs_that_are_apart",
    "test_contract_small_workspace",
    "test_contract_pybullet_named_poses_without_self_overlap",
]


@pytest.fixture(scope="session")
def hand(embodiment_name) -> Hand:
    return Hand(get_embodiment(embodiment_name))


def test_contract_spec_is_valid(hand):
    _, summary = validate(hand.embodiment)
    assert set(summary["zones"]) == set(hand.spec.zone_ids())


def test_contract_fk_shapes_and_palm_frame(hand):
    q = hand.model.random_q(5, torch.Generator().manual_seed(0))
    T = hand.model.link_transforms(q)
    assert T.shape == (5, len(hand.model.link_names), 4, 4)
    palm = hand.model.link_names.index(hand.spec.palm_link)
    torch.testing.assert_close(T[:, palm], torch.eye(4).expand(5, 4, 4), atol=1e-5, rtol=0)
    R = T[..., :3, :3]
    torch.testing.assert_close(R @ R.transpose(-1, -2), torch.eye(3).expand_as(R), atol=1e-4, rtol=0)


def test_contract_fk_is_differentiable(hand):
    q = hand.model.pose("canonical")[None].clone().requires_grad_(True)
    hand.handprint.at(hand.model, q)[..., :3].sum().backward()
    assert q.grad is not None and torch.isfinite(q.grad).all() and q.grad.abs().sum() > 0


def test_contract_fk_equals_pybullets_link_frames(hand):
    """The SDK's FK (pytorch_kinematics' frame tensor) against an independent reader of the same
    URDF: PyBullet's link frames at the same joints, mimic followers derived, base at the palm."""
    import pybullet as p

    from cotograsp_sdk.physics.protocol import PROTOCOLS
    from cotograsp_sdk.physics.simulate import HandSimulator

    q = hand.model.random_q(3, torch.Generator().manual_seed(1))
    T = hand.model.link_transforms(q).numpy()  # (3, L, 4, 4) link -> palm
    sim = HandSimulator(hand)
    try:
        sim._setup(PROTOCOLS["strict"])
        for b in range(len(q)):
            sim._reset_joints(q[b].numpy())
            for name, i in sim.link_index.items():
                if i < 0:
                    continue  # the base: placed by the simulator from this FK itself
                pos, orn = p.getLinkState(sim.body, i, computeForwardKinematics=True, physicsClientId=sim.client)[4:6]
                R = np.array(p.getMatrixFromQuaternion(orn)).reshape(3, 3)
                k = hand.model.link_names.index(name)
                np.testing.assert_allclose(T[b, k, :3, 3], pos, atol=1e-5, err_msg=f"{name} position, row {b}")
                np.testing.assert_allclose(T[b, k, :3, :3], R, atol=1e-5, err_msg=f"{name} rotation, row {b}")
    finally:
        sim.close()


def test_contract_handprint_size_zones_and_normals(hand):
    hp = hand.handprint
    assert hp.num_points == 2048
    assert hp.zone_ids() == hand.spec.zone_ids()
    torch.testing.assert_close(hp.normals.norm(dim=1), torch.ones(hp.num_points), atol=1e-4, rtol=0)


def test_contract_cached_handprint_is_the_built_one(hand, tmp_path, monkeypatch):
    """The handprint read from the cache is build_handprint's, bit for bit (the network's inputs
    are indexed by its point order), and another point count is another cache entry."""
    monkeypatch.setenv("COTO_HOME", str(tmp_path))
    built = build_handprint(hand.model, 256)
    first = load_or_build_handprint(hand.model, 256)  # a miss: built and written
    assert handprint_cache_path(hand.model, 256).is_file()
    assert handprint_cache_path(hand.model, 128) != handprint_cache_path(hand.model, 256)
    import cotograsp_sdk.handprint.handprint as module

    monkeypatch.setattr(module, "build_handprint", lambda *a, **k: pytest.fail("a cache hit built the handprint"))
    again = load_or_build_handprint(hand.model, 256)  # a hit
    for hp in (first, again):
        for name in ("points", "normals", "link_index", "zone"):
            assert torch.equal(getattr(hp, name), getattr(built, name)), name


def test_contract_handprint_points_are_fixed_material_points(hand):
    hp = hand.handprint
    q = hand.model.random_q(3, torch.Generator().manual_seed(1))
    H = hp.at(hand.model, q)
    T = hand.model.link_transforms(q)
    # Point i moved back into its link frame is the same link-local point for every q.
    for b in range(3):
        Tl = T[b, hp.link_index]
        local = ((H[b, :, :3] - Tl[:, :3, 3])[:, None, :] @ Tl[:, :3, :3]).squeeze(1)
        torch.testing.assert_close(local, hp.points, atol=1e-5, rtol=0)


def test_contract_link_blocks_move_as_each_point_by_its_link(hand):
    """Handprint.from_transforms moves every point in one matmul against all links' stacked
    transforms (the optimiser's inner loop); its naive twin moves every point by its own
    link's transform. Same points, normals and gradients in q, for the handprint and the
    whole surface E_pen reads; coordinates_from_transforms gives the same points (3, B, N)."""
    for points in (hand.handprint, hand.surface):
        q = hand.model.random_q(4, torch.Generator().manual_seed(2)).requires_grad_(True)
        T = hand.model.link_transforms(q)
        fast = points.from_transforms(T)
        p, n = transform_points(T, points.points, points.link_index, points.normals)
        naive = torch.cat([p, n], -1)
        torch.testing.assert_close(fast, naive, atol=1e-6, rtol=0)
        xyz = points.coordinates_from_transforms(T)
        torch.testing.assert_close(xyz.permute(1, 2, 0), p, atol=1e-6, rtol=0)
        w = torch.randn(p.shape, generator=torch.Generator().manual_seed(5))
        (g_xyz,) = torch.autograd.grad((xyz.permute(1, 2, 0) * w).sum(), q, retain_graph=True)
        (g_p,) = torch.autograd.grad((p * w).sum(), q, retain_graph=True)
        torch.testing.assert_close(g_xyz, g_p, atol=1e-4, rtol=1e-4)
        w = torch.randn(fast.shape, generator=torch.Generator().manual_seed(3))
        (g_fast,) = torch.autograd.grad((fast * w).sum(), q, retain_graph=True)
        (g_naive,) = torch.autograd.grad((naive * w).sum(), q)
        torch.testing.assert_close(g_fast, g_naive, atol=1e-4, rtol=1e-4)


def test_contract_sliced_self_penetration_equals_every_pair_and_slice(hand):
    """SelfCollision.sliced_penetration skips the pairs too far apart to count; its naive twin
    measures every slice pair of every checked pair. Same values and gradients in q; zero at
    the straight pose, whose gaps set the margins of links near each other by build."""
    col = hand.collision
    q = hand.model.random_q(16, torch.Generator().manual_seed(4)).requires_grad_(True)
    T = hand.model.link_transforms(q)
    fast = col.sliced_penetration(T)
    naive = torch.relu(col.slice_margin - col.slice_gaps(T)).amax(dim=(-1, -2)).sum(-1)
    torch.testing.assert_close(fast, naive, atol=1e-7, rtol=1e-6)
    (g_fast,) = torch.autograd.grad(fast.sum(), q, retain_graph=True)
    (g_naive,) = torch.autograd.grad(naive.sum(), q)
    torch.testing.assert_close(g_fast, g_naive, atol=1e-6, rtol=1e-5)
    assert col.sliced_penetration(hand.model.link_transforms(hand.model.pose("straight")[None]))[0] == 0


def test_contract_convention_palm_direction(hand):
    """Convention: palm_direction points out of the palm face, where the fingers curl to."""
    hp = hand.handprint
    H = hp.at(hand.model, hand.model.pose("straight")[None])[0]
    palm = torch.isin(hp.zone, torch.tensor(sorted(PALM_ZONE_IDS)))
    v = torch.tensor(hand.spec.palm_direction)
    assert (H[palm, 3:] @ v).mean() > 0.5  # palm handprint normals face the palm direction


def test_contract_named_poses_are_collision_free(hand):
    for name in ("open", "straight", "canonical"):
        assert hand.collision.describe(hand.model.pose(name)) == [], name


def test_contract_self_collision_detects_overlap(hand):
    # Random configurations of any real hand collide sometimes, and never all the time.
    q = hand.model.random_q(512, torch.Generator().manual_seed(2))
    rate = hand.collision.collides(q).float().mean()
    assert 0.0 < rate < 1.0


def test_contract_self_collision_skips_only_pairs_that_are_apart(hand):
    """The self-collision test skips link pairs by bounding spheres (whole links, then slices);
    its naive twin tests every pair point to point. Same verdicts on random configurations."""
    col = hand.collision
    q = hand.model.random_q(64, torch.Generator().manual_seed(3))
    T = hand.model.link_transforms(q)[:, col.link_idx]  # (B, G, 4, 4)
    P = (T[:, :, None, :3, :3] @ col.points[None, :, :, :, None]).squeeze(-1) + T[:, :, None, :3, 3]  # (B, G, P, 3)
    naive = torch.stack([torch.cdist(P[:, i], P[:, j]).amin(dim=(-1, -2)) < col.min_distance_m
                         for i, j in col.pairs.tolist()], dim=1)  # (B, pairs)
    assert naive.any() and torch.equal(col.colliding_pairs(q), naive)


def test_contract_small_workspace(hand, tmp_path, monkeypatch):
    """A small workspace, Hilbert-ordered; cached, it reads back as built, bit for bit."""
    monkeypatch.setenv("COTO_HOME", str(tmp_path))
    params = WorkspaceParams(num_points=512, num_configs=300)
    ws = load_or_build_workspace(hand.model, hand.handprint, hand.collision, params)  # a miss: built and written
    import cotograsp_sdk.handprint.workspace as module

    monkeypatch.setattr(module, "build_workspace", lambda *a, **k: pytest.fail("a cache hit built the workspace"))
    again = load_or_build_workspace(hand.model, hand.handprint, hand.collision, params)
    assert torch.equal(again.points, ws.points) and again.build_seconds == ws.build_seconds
    assert again.cache_path == ws.cache_path == workspace_cache_path(hand.model, hand.handprint, params)
    p = ws.points
    assert p.shape == (512, 3) and torch.isfinite(p).all()
    # Hilbert order: neighbours in index are much closer than random pairs.
    step = (p[1:] - p[:-1]).norm(dim=1).mean()
    rand = (p[torch.randperm(512, generator=torch.Generator().manual_seed(0))] - p).norm(dim=1).mean()
    assert step < 0.3 * rand


def test_contract_pybullet_named_poses_without_self_overlap(hand):
    """In PyBullet, with the SDK's collision filters (parent, grandparent, ignore pairs), the
    named poses have no overlapping links: overlapping links make the simulated hand explode."""
    from cotograsp_sdk.physics.protocol import PROTOCOLS
    from cotograsp_sdk.physics.simulate import HandSimulator
    from cotograsp_sdk.tolerances import FINAL_MAX_SELF_OVERLAP_M
    import pybullet as p

    sim = HandSimulator(hand)
    try:
        sim._setup(PROTOCOLS["cotograsp"])
        for name in ("open", "straight", "canonical"):
            for i, v in zip(sim.joint_ids, hand.model.pose(name).numpy()):
                p.resetJointState(sim.body, i, float(v), physicsClientId=sim.client)
            p.performCollisionDetection(physicsClientId=sim.client)
            overlap = max([-cp[8] for cp in p.getContactPoints(sim.body, sim.body, physicsClientId=sim.client)] + [0.0])
            assert overlap <= FINAL_MAX_SELF_OVERLAP_M, f"pose {name!r}: links overlap by {overlap * 1000:.1f} mm in PyBullet"
    finally:
        sim.close()
