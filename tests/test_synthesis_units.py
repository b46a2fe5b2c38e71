"""Grasp-synthesis building blocks on real geometry: force closure, pose sampling, energy."""

from __future__ import annotations

import numpy as np
import pytest
import torch
import trimesh

from cotograsp_sdk.hand import load_hand
from cotograsp_sdk.objects.geometry import ObjectGeometry
from cotograsp_sdk.objects.loading import load_object
from cotograsp_sdk.synthesis.energy import POSE_REFINE_MAX_M, ContactTargets, GraspEnergy, _clamp_norm, refined_pose
from cotograsp_sdk.synthesis.force_closure import (closure_quality, contact_wrenches, contacts_in_force_closure,
                                                   ferrari_canny, is_force_closure, origin_separated,
                                                   project_zone_barycentres, spread_out)
from cotograsp_sdk.synthesis.pose_sampling import PALM_STANDOFF_M, PoseSampler


def _sphere_contacts(angles_deg, r=0.04):
    a = np.radians(angles_deg)
    p = np.stack([r * np.cos(a), r * np.sin(a), np.zeros_like(a)], 1)
    return p, -p / r  # inward normals


def test_force_closure_three_fingers_around_a_sphere():
    p, n = _sphere_contacts([0, 120, 240])
    assert is_force_closure(contact_wrenches(p, n, np.zeros(3), 0.04))


def test_no_force_closure_all_on_one_side_or_two_points():
    p, n = _sphere_contacts([0, 20, 40])
    assert not is_force_closure(contact_wrenches(p, n, np.zeros(3), 0.04))
    p, n = _sphere_contacts([0, 180])  # point contacts cannot resist torque about their axis
    assert not is_force_closure(contact_wrenches(p, n, np.zeros(3), 0.04))


def test_contact_wrenches_equal_the_contact_by_contact_construction():
    """contact_wrenches builds every cone at once; its naive twin builds one edge of one contact
    at a time. Equal bit for bit (the verdicts at the hull's margin depend on the last bit),
    normals near x (the other tangent branch) included."""
    def naive(points, normals, centre, radius_m, mu, edges):
        out = []
        for p, n in zip(points, normals):
            t1 = np.cross(n, [1.0, 0, 0] if abs(n[0]) < 0.9 else [0, 1.0, 0])
            t1 /= np.linalg.norm(t1)
            t2 = np.cross(n, t1)
            for a in np.linspace(0, 2 * np.pi, edges, endpoint=False):
                f = n + mu * (np.cos(a) * t1 + np.sin(a) * t2)
                f /= np.linalg.norm(f)
                out.append(np.concatenate([f, np.cross(p - centre, f) / radius_m]))
        return np.asarray(out)

    rng = np.random.default_rng(3)
    for k in range(1, 40):
        p, n = rng.normal(size=(k % 13 + 1, 3)) * 0.05, rng.normal(size=(k % 13 + 1, 3))
        n /= np.linalg.norm(n, axis=1, keepdims=True)
        n[0] = [0.95, 0.1, np.sqrt(1 - 0.95 ** 2 - 0.1 ** 2)] if k % 3 == 0 else n[0]
        mu, edges = (0.3, 8) if k % 2 else (0.6, 4)
        assert np.array_equal(contact_wrenches(p, n, np.full(3, 0.01), 0.04, mu, edges),
                              naive(p, n, np.full(3, 0.01), 0.04, mu, edges))


def test_a_set_found_separated_from_the_origin_is_not_in_force_closure():
    """origin_separated only ever rejects: on random contact sets its naive twin, Qhull's
    largest ball about the origin, finds none wherever it says separated; and it rejects
    nearly every set that is not in force closure (what makes it worth running first: each one
    it misses costs a 6-D hull)."""
    rng = np.random.default_rng(1)
    separated = not_closed = 0
    for k in range(400):
        m = int(rng.integers(2, 10))
        p = rng.normal(size=(m, 3))
        p *= 0.04 / np.linalg.norm(p, axis=1, keepdims=True)
        n = -p / 0.04 + rng.normal(size=(m, 3)) * rng.uniform(0, 1.5)
        n /= np.linalg.norm(n, axis=1, keepdims=True)
        if k % 3 == 0:
            p[:, 2] *= 0.1  # flat sets: torques about one axis dominate
        W = contact_wrenches(p, n, np.zeros(3), 0.04)
        radius = ferrari_canny(W)
        assert closure_quality(W) == radius  # the record's contact_closure: the hull's value, or -1 proved without it
        if origin_separated(W):
            assert radius == -1.0
            separated += 1
        not_closed += radius == -1.0
    assert 0.95 * not_closed < separated <= not_closed < 400


def test_the_halved_cones_first_give_the_full_tests_verdict():
    """contacts_in_force_closure tests every other cone edge first; its naive twin, the full
    test, agrees on random contact sets on a sphere (2-12 contacts, both verdicts present)."""
    rng = np.random.default_rng(0)
    verdicts = []
    for _ in range(150):
        k = int(rng.integers(2, 13))
        p, n = _sphere_contacts(rng.uniform(0, 360, k))
        p[:, 2] = rng.uniform(-0.01, 0.01, k)  # off the equator: not all torques about one axis
        full = is_force_closure(contact_wrenches(p, n, np.zeros(3), 0.04))
        assert contacts_in_force_closure(p, n, 0.04) == full
        verdicts.append(full)
    assert 0 < sum(verdicts) < len(verdicts)


def test_a_power_grasps_many_contacts_get_the_full_tests_verdict():
    """Sets of 7-22 contacts (where a spread-out subset of 6 is tested first) get the verdict
    of the full test, the naive twin, in both directions (here 38 of the 60 are proved by the
    subset, and one in closure whose subset is not is still found)."""
    rng = np.random.default_rng(3)
    verdicts = []
    for _ in range(60):
        k = int(rng.integers(7, 23))
        p, n = _sphere_contacts(rng.uniform(0, 360 if rng.random() < 0.6 else 150, k))
        p[:, 2] = rng.uniform(-0.01, 0.01, k)
        full = is_force_closure(contact_wrenches(p, n, np.zeros(3), 0.04))
        assert contacts_in_force_closure(p, n, 0.04) == full
        verdicts.append(full)
    assert 0 < sum(verdicts) < len(verdicts)


def test_spread_out_picks_each_point_farthest_from_those_before():
    rng = np.random.default_rng(0)
    points = rng.normal(size=(30, 3))
    chosen = spread_out(points, 6)
    assert chosen[0] == 0 and len(set(chosen.tolist())) == 6
    for j in range(1, 6):  # naive twin: the farthest point from the chosen so far, by brute force
        gaps = [min(np.linalg.norm(points[i] - points[c]) for c in chosen[:j]) for i in range(30)]
        assert chosen[j] == int(np.argmax(gaps))
    assert len(spread_out(points[:4], 6)) == 4


def test_barycentres_far_from_the_object_are_dropped():
    def nearest(x):
        d = np.linalg.norm(x, axis=1)
        return x / d[:, None] * 0.04, x / d[:, None], np.abs(d - 0.04)

    pts, normals = project_zone_barycentres({10: np.array([[0.05, 0, 0]]), 22: np.array([[0.2, 0, 0]])}, nearest)
    assert list(pts) == [10] and np.allclose(normals[10], [-1, 0, 0])


def test_a_sub_workspace_is_drawn_once_and_then_read_from_the_cache(monkeypatch, tmp_path):
    """A topology's collision-free configurations are drawn once per hand (seconds) and cached;
    a second sampler, in a fresh process as far as it knows, reads them and gets the same
    sub-workspace without drawing; a cache file cut short is drawn again."""
    import cotograsp_sdk.synthesis.pose_sampling as pose_sampling

    monkeypatch.setenv("COTO_HOME", str(tmp_path))
    hand = load_hand("allegro")
    zones = frozenset(hand.topology("M3").zones)
    first = PoseSampler(hand, seed=0).sub_workspace(zones)
    assert len(list((tmp_path / "cache" / "sub_workspaces").glob("allegro-*.npz"))) == 1

    def no_draw(*args, **kwargs):
        raise AssertionError("drew the configurations again")
    monkeypatch.setattr(pose_sampling, "sample_collision_free", no_draw)
    assert np.array_equal(PoseSampler(hand, seed=5).sub_workspace(zones), first)
    monkeypatch.undo()  # a cut-short cache file is drawn again, to the same configurations
    monkeypatch.setenv("COTO_HOME", str(tmp_path))
    cached = next((tmp_path / "cache" / "sub_workspaces").glob("allegro-*.npz"))
    cached.write_bytes(cached.read_bytes()[:100])
    with pytest.warns(UserWarning, match="does not read back"):
        assert np.array_equal(PoseSampler(hand, seed=0).sub_workspace(zones), first)
    with np.load(cached) as d:
        assert d["q"].shape[0] == pose_sampling.SUB_WORKSPACE_CONFIGS
    np.savez(cached, q=np.zeros((3, hand.model.dof)))  # readable, but not the configurations it should hold
    with pytest.warns(UserWarning, match="not the ones expected"):
        assert np.array_equal(PoseSampler(hand, seed=0).sub_workspace(zones), first)


@pytest.mark.parametrize("hand_name", ["allegro", "shadow"])
def test_palm_free_pose_respects_the_yaml_constraints(hand_name, ball):
    hand = load_hand(hand_name)
    obj, geo = ball
    ps = hand.spec.pose_sampling
    sampler = PoseSampler(hand, seed=0)
    surface = geo.surface_samples(1000)[0].numpy()
    m3 = hand.topology("M3")
    for _ in range(5):
        T = sampler.sample(frozenset(m3.zones), None, None, surface)
        centre = T[:3, 3]
        assert np.linalg.norm(centre - ps.workspace_centre_m) < ps.radius_m and centre[2] >= ps.min_height_m
        placed = surface @ T[:3, :3].T + T[:3, 3]
        gap = np.linalg.norm(placed[:, None] - sampler.palm_points[None], axis=-1).min()
        assert gap >= ps.palm_clearance_m


@pytest.mark.parametrize("hand_name", ["allegro", "shadow"])
def test_opposition_pose_puts_the_object_between_the_fingers(hand_name, ball):
    from cotograsp_sdk.synthesis.pose_sampling import OPPOSITION_TOLERANCE_M

    hand = load_hand(hand_name)
    obj, geo = ball
    sampler = PoseSampler(hand, seed=0, opposition=True)
    surface = geo.surface_samples(1000)[0].numpy()
    m3 = frozenset(hand.topology("M3").zones)  # index pad and thumb: two parts
    assert sampler.part_centres(m3).shape == (2000, 2, 3)  # per drawn configuration: index, thumb
    for _ in range(3):
        T, q = sampler.sample_with_configuration(m3, None, None, surface)
        # The object's centre is the mean of the index and thumb zone centres at the
        # configuration the pose was made from (forward kinematics of the returned joints) ...
        H = hand.handprint.at(hand.model, torch.as_tensor(q, dtype=torch.float32)[None], normals=False)[0].detach().numpy()
        zone = hand.handprint.zone.numpy()
        drawn = np.stack([H[np.isin(zone, [10, 11])].mean(0), H[zone == 22].mean(0)])
        np.testing.assert_allclose(drawn.mean(0), T[:3, 3], atol=1e-5)
        # ... and both lie on the ball's surface (radius 3 cm): with the centre between them,
        # on opposite sides of it.
        local = (drawn - T[:3, 3]) @ T[:3, :3]
        assert np.all(np.abs(np.linalg.norm(local, axis=1) - 0.03) < OPPOSITION_TOLERANCE_M + 0.002)
        placed = surface @ T[:3, :3].T + T[:3, 3]
        assert np.linalg.norm(placed[:, None] - sampler.palm_points[None], axis=-1).min() >= hand.spec.pose_sampling.palm_clearance_m
    # Zones on one finger only have nothing to oppose: the paper's placement is used.
    assert sampler.part_centres(frozenset({10, 11})).shape[1] == 1
    T, q = sampler.sample_with_configuration(frozenset({10, 11}), None, None, surface)
    assert q is None and np.any(np.all(np.abs(sampler.sub_workspace(frozenset({10, 11})) - T[:3, 3]) < 1e-9, axis=1))


@pytest.mark.parametrize("hand_name", ["allegro", "shadow"])
def test_palm_pose_faces_the_object(hand_name, ball):
    hand = load_hand(hand_name)
    obj, geo = ball
    sampler = PoseSampler(hand, seed=1)
    hp, hf = geo.hull.sample(500, return_index=True, seed=0)  # seeded: not the global RNG, which other tests move
    T = sampler.sample(frozenset({1, 10, 22}), hp, geo.hull.face_normals[hf], None)
    centre_in_palm = T[:3, 3]  # where the object's centre is, seen from the palm
    to_object = centre_in_palm - sampler.palm_contact_centre(frozenset({1}))  # zone 1 is the topology's palm zone
    assert to_object @ np.asarray(hand.spec.palm_direction) / np.linalg.norm(to_object) > 0.99
    assert 0.027 < np.linalg.norm(to_object) < 0.037  # radius 3 cm + 2 mm standoff


@pytest.mark.parametrize("hand_name", ["allegro", "shadow"])
def test_palm_pose_lies_flat_on_a_box_face(hand_name, tmp_path):
    """On a box the palm faces a face square on (along the inward normal where it touches),
    its palm zones' centre 2 mm off that face: not tilted towards the box's centre."""
    hand = load_hand(hand_name)
    path = tmp_path / "box.stl"
    trimesh.creation.box(extents=(0.06, 0.05, 0.04)).export(path)
    geo = ObjectGeometry(load_object(path), resolution=24, use_cache=False)
    hp, hf = geo.hull.sample(500, return_index=True, seed=0)  # seeded: not the global RNG, which other tests move
    sampler = PoseSampler(hand, seed=3)
    palm_zones = frozenset({1})
    for _ in range(5):
        T = np.linalg.inv(sampler.sample(frozenset({1, 10, 22}), hp, geo.hull.face_normals[hf], None))  # palm -> object
        facing = T[:3, :3] @ np.asarray(hand.spec.palm_direction)  # the palm's normal, object frame
        axis = int(np.argmax(np.abs(facing)))
        assert abs(facing[axis]) > 1 - 1e-6  # square on to one face
        contact = T[:3, :3] @ sampler.palm_contact_centre(palm_zones) + T[:3, 3]
        half = np.array([0.03, 0.025, 0.02])[axis]
        assert abs(contact[axis]) == pytest.approx(half + PALM_STANDOFF_M, abs=1e-6)
        assert np.sign(contact[axis]) == -np.sign(facing[axis])  # outside the face, facing in


def test_energy_optimisation_pulls_fingertips_to_targets(ball):
    hand = load_hand("allegro")
    obj, geo = ball
    energy = GraspEnergy(hand, geo)
    # Targets: where zones 10 and 22 are at a hand-chosen pinch pose.
    q_goal = hand.model.pose("canonical").clone()
    H = hand.handprint.at(hand.model, q_goal[None])[0, :, :3].detach()
    z = hand.handprint.zone
    T_po = torch.eye(4)[None]
    T_po[0, :3, 3] = torch.tensor([5.0, 0, 0])  # object 5 m away: only E_dist, E_j, E_spen act
    # One target per zone, in the object's frame: the zone's first handprint point at q_goal.
    targets = ContactTargets.from_lists([{10: H[z == 10][0] - T_po[0, :3, 3], 22: H[z == 22][0] - T_po[0, :3, 3]}])
    active = torch.zeros(1, 23, dtype=torch.bool)
    active[0, [10, 11, 22]] = True
    q0 = hand.model.pose("open")[None]
    before = energy.terms(q0, T_po, targets, active, late=True)["dist"]
    q, T_after, terms, iters = energy.optimise(q0, T_po, targets, active, iterations=150, refine_pose=False)
    assert terms["dist"][0] < 0.2 * before[0]
    assert torch.equal(T_after, T_po)  # no refinement asked for
    assert (q >= hand.model.lower - 1e-6).all() and (q <= hand.model.upper + 1e-6).all()
    assert terms["pen"][0] == 0


def test_whole_surface_e_pen_sees_the_back_of_the_palm(ball):
    """The handprint holds only the palm's front face: an object 4 mm into the back of the palm
    costs nothing on it, and costs energy with whole_surface (every link's whole surface)."""
    hand = load_hand("shadow")
    obj, geo = ball
    q = hand.model.pose("straight")[None]
    T_po = torch.eye(4)[None]
    T_po[0, :3, 3] = torch.tensor([0.011, 0.0111 + 0.03 - 0.004, 0.038])  # palm box: back face at y = +11.1 mm
    handprint = hand.handprint_in_object(q[0], T_po[0].double().numpy())[:, :3]
    assert geo.signed_distance(handprint).min() > 0.005  # the handprint is well clear
    args = (q, T_po, ContactTargets.from_lists([{}]), torch.zeros(1, 23, dtype=torch.bool))
    assert GraspEnergy(hand, geo).terms(*args, late=True)["pen"][0] == 0
    assert GraspEnergy(hand, geo, whole_surface=True).terms(*args, late=True)["pen"][0] > 0.01  # metres, summed


def test_pose_refinement_is_bounded_and_turns_about_the_object_centre():
    T = torch.eye(4)[None].repeat(2, 1, 1)
    T[:, :3, 3] = torch.tensor([0.1, 0.0, 0.05])
    dt = torch.tensor([[0.01, 0, 0], [0, 0, 0]])
    dr = torch.tensor([[0, 0, 0], [0, 0, np.pi / 2]])
    out = refined_pose(T, dt, dr)
    assert torch.allclose(out[0, :3, 3], torch.tensor([0.11, 0.0, 0.05]))  # translation only
    assert torch.allclose(out[1, :3, 3], T[1, :3, 3])  # a turn keeps the object's centre in place
    assert torch.allclose(out[1, :3, :3] @ torch.tensor([1.0, 0, 0]), torch.tensor([0.0, 1, 0]), atol=1e-6)
    big = _clamp_norm(torch.tensor([[0.3, 0.4, 0.0]]), POSE_REFINE_MAX_M)
    assert torch.isclose(big.norm(), torch.tensor(POSE_REFINE_MAX_M))


def test_final_check_keeps_only_topology_correct_shallow_grasps():
    """With the shipped Allegro network on the bundled toy cylinder, every returned M12 grasp
    reads as M12 and overlaps the object and itself no deeper than the final check allows."""
    from cotograsp_sdk.objects.sets import object_set
    from cotograsp_sdk.synthesis.pipeline import GraspSynthesizer
    from cotograsp_sdk.tolerances import FINAL_MAX_PENETRATION_M, FINAL_MAX_SELF_OVERLAP_M

    obj = next(e for e in object_set("dev") if e.name == "toy_cylinder").load()
    result = GraspSynthesizer(load_hand("allegro")).run(obj, "M12", num=2, seed=0)
    stats = result.stats
    assert result.grasps and stats.final_checks >= len(result.grasps)
    for g in result.grasps:
        assert g.checks.final_check and "M12" in g.recognition.tied
        worst = max(g.max_penetration_mm, g.physics_penetration_mm, g.engine_penetration_mm)
        assert worst <= FINAL_MAX_PENETRATION_M * 1000 and g.engine_self_overlap_mm <= FINAL_MAX_SELF_OVERLAP_M * 1000


def test_the_closing_check_returns_a_grasp_it_lost_only_when_none_is_kept_and_never_an_untouched_one():
    """Shadow on the toy cylinder, one pose per grasp (seed 0 or 5): strict's closing keeps the one
    M12 grasp, which is returned; it loses the one M3 grasp with the hand still touching, which is
    returned, marked so; it leaves the one M7 grasp untouched, and nothing is returned."""
    from cotograsp_sdk.objects.sets import object_set
    from cotograsp_sdk.physics.outcome import lost_contact, untouched_after_closing
    from cotograsp_sdk.physics.protocol import protocol
    from cotograsp_sdk.physics.simulate import HandSimulator
    from cotograsp_sdk.synthesis.options import SynthesisOptions
    from cotograsp_sdk.synthesis.pipeline import GraspSynthesizer, NoGraspFound

    hand, strict = load_hand("shadow"), protocol("strict")
    obj = next(e for e in object_set("dev") if e.name == "toy_cylinder").load()
    geo = ObjectGeometry(obj)
    synth, sim = GraspSynthesizer(hand, options=SynthesisOptions(closing_check=True, pose_budget=1)), HandSimulator(hand)
    for topology, seed, kept in (("M12", 0, True), ("M3", 0, False)):
        result = synth.run(obj, topology, num=1, seed=seed, geometry=geo)
        (g,) = result.grasps
        assert (result.stats.closing_checks, result.stats.closing_passed, result.stats.closing_untouched) == (1, kept, 0)
        assert g.checks.closing_check is kept and result.stats.timings_s["closing_check"] > 0
        # The record, read back as the bench reads it, closes the same way (a full run's closing is
        # the closing-only run's: test_physics).
        closing = sim.run(g.q(hand), g.q(hand), g.T_palm_objectcentred(obj), geo, strict, g.max_penetration_mm / 1000,
                          pushes=False)
        assert lost_contact(closing, strict) is not kept and closing.success is kept
        assert not untouched_after_closing(closing)
        assert g.closing_contacts == closing.contacts > 0
    with pytest.raises(NoGraspFound, match=r"closing check 0/1 \(1 left the object untouched\)") as refused:
        synth.run(obj, "M7", num=1, seed=5, geometry=geo)
    assert refused.value.stats.closing_untouched == 1


def test_a_closing_with_too_few_contact_points_is_set_aside_until_the_search_ends_short():
    """Shadow, toy cylinder, M12, seed 0: the first pose's grasp closes with 5 contact points, the
    next pose's with 8. Asking for 6 returns the second; asking for 100 returns the first anyway,
    once the one pose is spent (the record says how many points it had)."""
    from cotograsp_sdk.objects.sets import object_set
    from cotograsp_sdk.synthesis.options import SynthesisOptions
    from cotograsp_sdk.synthesis.pipeline import GraspSynthesizer

    hand = load_hand("shadow")
    obj = next(e for e in object_set("dev") if e.name == "toy_cylinder").load()
    geo = ObjectGeometry(obj)
    for minimum, poses, contacts in ((6, 3, 8), (100, 1, 5)):
        synth = GraspSynthesizer(hand, options=SynthesisOptions(closing_min_contacts=minimum, pose_budget=poses))
        result = synth.run(obj, "M12", num=1, seed=0, geometry=geo)
        (g,) = result.grasps
        assert (g.closing_contacts, g.checks.closing_check, result.stats.closing_few_contacts) == (contacts, True, 1)


def test_opposition_poses_start_the_optimiser_from_their_own_configuration(monkeypatch):
    """With opposition_poses, every candidate is optimised from the named starts and from the
    configuration its pose was drawn with (its index and thumb on the object)."""
    from cotograsp_sdk.objects.sets import object_set
    from cotograsp_sdk.synthesis import pipeline

    hand = load_hand("allegro")
    obj = next(e for e in object_set("dev") if e.name == "toy_cylinder").load()
    synth = pipeline.GraspSynthesizer(hand, options=pipeline.SynthesisOptions(opposition_poses=True))
    seen = []
    original = pipeline.GraspEnergy.optimise

    def spy(self, q0, *args, **kwargs):
        seen.append(q0.clone())
        return original(self, q0, *args, **kwargs)

    monkeypatch.setattr(pipeline.GraspEnergy, "optimise", spy)
    drawn = []
    sample = synth._candidates

    def candidates(*args, **kwargs):
        accepted, left = sample(*args, **kwargs)
        drawn.append((len(accepted), [torch.as_tensor(a["q_drawn"], dtype=torch.float32) for a in accepted
                                      if a["q_drawn"] is not None]))
        return accepted, left

    monkeypatch.setattr(synth, "_candidates", candidates)
    result = synth.run(obj, "M3", num=1, seed=0)
    assert result.grasps and len(seen) == len(drawn) >= 1
    assert any(q_drawn for _, q_drawn in drawn)
    for q0, (B, q_drawn) in zip(seen, drawn):
        # canonical and open for every candidate, then one row per drawn configuration
        assert q0.shape == (2 * B + len(q_drawn), hand.model.dof)
        assert torch.equal(q0[:B], hand.model.pose("canonical").expand(B, -1))
        if q_drawn:
            assert torch.equal(q0[2 * B:], torch.stack(q_drawn))
    assert all(g.start in ("canonical", "open", "drawn") for g in result.grasps)


def test_same_seed_same_grasps_whatever_ran_before():
    """A seeded run gives the same grasps in a fresh synthesiser and in one that served another
    topology first (a bench worker's history): nothing unseeded, nothing order-dependent."""
    from cotograsp_sdk.objects.sets import object_set
    from cotograsp_sdk.synthesis.pipeline import GraspSynthesizer

    hand = load_hand("allegro")
    obj = next(e for e in object_set("dev") if e.name == "toy_cylinder").load()
    fresh = GraspSynthesizer(hand).run(obj, "M12", num=1, seed=3)
    used = GraspSynthesizer(hand)
    used.run(obj, "M3", num=1, seed=5)
    again = used.run(obj, "M12", num=1, seed=3)
    assert [g.joints for g in fresh.grasps] == [g.joints for g in again.grasps]
    assert [g.T_palm_objectfile for g in fresh.grasps] == [g.T_palm_objectfile for g in again.grasps]


def _sphere_nearest(r):
    def nearest(x):
        d = np.linalg.norm(x, axis=1)
        return x / d[:, None] * r, x / d[:, None], np.abs(d - r)
    return nearest


def test_stable_targets_pick_opposing_contacts():
    """Two zones, each predicted over a patch of a 4 cm sphere: the barycentres are 90 degrees
    apart (their unit normal forces push the ball out); each patch also reaches points that
    lie opposite one another, which is what the choice must find."""
    from cotograsp_sdk.synthesis.stable_targets import stable_targets, wrench_residual

    r = 0.04
    a = np.radians(np.linspace(-60, 60, 13))
    patch_x = np.stack([r * np.cos(a), r * np.sin(a), np.zeros_like(a)], 1)  # around +x
    patch_y = np.stack([r * np.sin(a) * 0, r * np.cos(a), r * np.sin(a)], 1)  # around +y
    patch_y = np.concatenate([patch_y, [[-r * np.cos(np.radians(45)), -r * np.sin(np.radians(45)), 0.0]]])
    nearest = _sphere_nearest(r)
    points, normals = stable_targets({10: patch_x, 22: patch_y}, nearest, r, np.random.default_rng(0))
    P, N = np.stack([points[10], points[22]]), np.stack([normals[10], normals[22]])
    bary, bary_n = np.stack([patch_x.mean(0), patch_y.mean(0)]), None
    bp, bn, _ = nearest(bary)
    assert wrench_residual(P, N, r) < 0.2 * wrench_residual(bp, -bn, r)
    assert np.dot(N[0], N[1]) < -0.9  # nearly opposite normals
    antipodal = np.stack([[r, 0, 0], [-r, 0, 0]])
    assert wrench_residual(antipodal, -antipodal / r, r) < 1e-12


def test_wrench_energy_weighs_each_hand_part_as_one_push():
    """E_wrench's per-target weights: 1 / the number of the row's targets on the same hand
    part (the closing presses once per finger), 0 where padded; a per-target count its oracle."""
    from cotograsp_sdk.synthesis.energy import part_weights
    from cotograsp_sdk.zones import ZONES

    assert part_weights(torch.tensor([[10, 20, 21, 22]]), torch.ones(1, 4, dtype=torch.bool)).tolist() == \
        [[1.0, pytest.approx(1 / 3), pytest.approx(1 / 3), pytest.approx(1 / 3)]]
    rng = np.random.default_rng(0)
    for _ in range(50):
        K = int(rng.integers(1, 9))
        z = rng.choice(sorted(ZONES), size=K, replace=False).tolist()
        parts = [ZONES[i][1] for i in z]
        got = part_weights(torch.tensor([z + [0] * (9 - K)]), torch.tensor([[True] * K + [False] * (9 - K)]))[0]
        assert np.allclose(got[:K].numpy(), [1 / parts.count(q) for q in parts]) and (got[K:] == 0).all()


def test_stable_targets_drop_zones_far_from_the_object():
    from cotograsp_sdk.synthesis.stable_targets import stable_targets

    points, normals = stable_targets({10: np.array([[0.05, 0, 0]]), 22: np.array([[0.2, 0, 0]])}, _sphere_nearest(0.04),
                                     0.04, np.random.default_rng(0))
    assert list(points) == [10] and np.allclose(normals[10], [-1, 0, 0])


def _ball_at_thumb_pad(hand):
    """Allegro's canonical joints (1, D), requiring grad, and T_palm_object (1, 4, 4) that puts
    the ball's centre at the thumb pad (zone 22); also the handprint points (N, 3) and zones."""
    q = hand.model.pose("canonical")[None].clone().requires_grad_(True)
    T_po = torch.eye(4)[None]
    H = hand.handprint.at(hand.model, q.detach())[0, :, :3]
    z = hand.handprint.zone
    T_po[0, :3, 3] = H[z == 22].mean(0)
    return q, T_po, H, z


def test_wrench_energy_is_differentiable_and_off_by_default(ball):
    hand = load_hand("allegro")
    obj, geo = ball
    q, T_po, H, z = _ball_at_thumb_pad(hand)
    targets = ContactTargets.from_lists([{10: torch.tensor([0.03, 0, 0]), 22: torch.tensor([-0.03, 0, 0])}])
    active = torch.zeros(1, 23, dtype=torch.bool)
    active[0, [10, 11, 22]] = True
    assert GraspEnergy(hand, geo).terms(q, T_po, targets, active, late=True)["wrench"].item() == 0.0
    on = GraspEnergy(hand, geo, wrench=True)
    e = on.terms(q, T_po, targets, active, late=True)["wrench"]
    (g,) = torch.autograd.grad(e.sum(), q)
    assert e.item() > 0 and torch.isfinite(g).all() and g.abs().sum() > 0
    with torch.no_grad():  # the final terms are computed without autograd
        assert torch.isfinite(on.terms(q.detach(), T_po, targets, active, late=True)["wrench"]).all()


def test_touch_energy_pulls_only_requested_zones_that_miss_the_object(ball):
    """E_touch is (gap - TOUCH_GAP_M)^2 of each requested zone's nearest sub-sampled point, a
    naive per-zone loop its oracle; a zone inside the ball adds nothing; off by default."""
    from cotograsp_sdk.synthesis.energy import HANDPRINT_STRIDE, TOUCH_GAP_M

    hand = load_hand("allegro")
    obj, geo = ball
    q, T_po, H, z = _ball_at_thumb_pad(hand)  # zone 22 touches
    targets = ContactTargets.from_lists([{22: torch.tensor([-0.03, 0, 0])}])
    active = torch.zeros(1, 23, dtype=torch.bool)
    active[0, [10, 22]] = True
    assert GraspEnergy(hand, geo).terms(q, T_po, targets, active, late=False)["touch"].item() > 0  # computed, weight 0
    assert GraspEnergy(hand, geo).w["touch"] == 0.0 and GraspEnergy(hand, geo, touch=True).w["touch"] > 0
    e = GraspEnergy(hand, geo, touch=True).terms(q, T_po, targets, active, late=False)["touch"]
    every = torch.arange(0, len(z), HANDPRINT_STRIDE)
    sdf = geo.signed_distance((H[every] - T_po[0, :3, 3]))  # identity rotation: object frame = palm frame - t
    naive = sum(max(float(sdf[z[every] == k].min()) - TOUCH_GAP_M, 0.0) ** 2 for k in (10, 22))
    assert float(sdf[z[every] == 22].min()) < 0 < float(sdf[z[every] == 10].min()) - TOUCH_GAP_M
    assert e.item() == pytest.approx(naive, rel=1e-4)
    (g,) = torch.autograd.grad(e.sum(), q)
    assert torch.isfinite(g).all() and g.abs().sum() > 0
    active[0, 10] = False
    assert GraspEnergy(hand, geo, touch=True).terms(q.detach(), T_po, targets, active, late=False)["touch"].item() == 0.0


def test_contact_imbalance_of_opposed_and_one_sided_contacts():
    """Thumb and index pressing from opposite sides cancel (0); both from one side add (1)."""
    from cotograsp_sdk.synthesis.stability import PartContacts

    zone = torch.tensor([10, 10, 22, 22, 4])
    touching = torch.tensor([True, True, True, True, False])
    sdf = torch.tensor([-0.001, 0.002, -0.001, 0.003, 0.0])
    points = torch.zeros(5, 3)
    opposed = torch.tensor([[1.0, 0, 0], [0, 1, 0], [-1, 0, 0], [0, -1, 0], [0, 0, 1]])  # outward gradients
    assert PartContacts.of(points, zone, touching, sdf, opposed).imbalance() == pytest.approx(0.0)
    same = torch.tensor([[1.0, 0, 0], [0, 1, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]])
    assert PartContacts.of(points, zone, touching, sdf, same).imbalance() == pytest.approx(1.0)
    one_part = torch.tensor([True, False, False, False, False])
    assert PartContacts.of(points, zone, one_part, sdf, same).imbalance() == 1.0


def test_fingers_in_reach_counts_fingers_not_points_nor_the_palm():
    """A finger counts once however many of its points lie within the closing's 2 cm; a finger
    just beyond it and the palm do not count."""
    from cotograsp_sdk.synthesis.stability import fingers_in_reach
    from cotograsp_sdk.tolerances import CLOSING_REACH_M

    zone = torch.tensor([22, 22, 10, 14, 18, 3])  # thumb x2, index, middle, little; palm
    sdf = torch.tensor([-0.001, 0.004, 0.019, CLOSING_REACH_M + 0.001, 0.05, 0.0])
    assert fingers_in_reach(zone, sdf) == 2  # thumb, index
    assert fingers_in_reach(zone, sdf, reach_m=0.03) == 3  # and the middle finger
    assert fingers_in_reach(zone[5:], sdf[5:]) == 0  # the palm alone


def test_part_force_closure_of_three_and_two_fingers_on_a_sphere():
    """One contact per finger (the deepest): thumb, index and middle 120 deg apart around a
    sphere are in force closure at friction 0.6; thumb and index alone cannot resist a torque
    about the line through them (-1); the quality grows with friction."""
    from cotograsp_sdk.synthesis.stability import PartContacts

    p, n = _sphere_contacts([0, 120, 240])
    zone = torch.tensor([22, 10, 14])  # thumb, index and middle distal
    points, gradient = torch.tensor(p, dtype=torch.float32), torch.tensor(-n, dtype=torch.float32)  # outward
    touching, sdf = torch.ones(3, dtype=torch.bool), torch.full((3,), -0.001)
    parts = PartContacts.of(points, zone, touching, sdf, gradient)
    three = parts.force_closure(0.04, mu=0.6)
    assert three > 0
    assert parts.force_closure(0.04, mu=1.0) > three
    two = torch.tensor([True, True, False])
    assert PartContacts.of(points, zone, two, sdf, gradient).force_closure(0.04, mu=0.6) == -1.0
    same_finger = torch.tensor([10, 10, 10])  # one finger: one contact, never force closure
    assert PartContacts.of(points, same_finger, touching, sdf, gradient).force_closure(0.04, mu=0.6) == -1.0


def test_the_fused_sdf_and_depth_lookup_equals_the_two_lookups(ball):
    """signed_distance_and_physics_depth is one two-field grid lookup; its oracle is the two
    single-field lookups it replaces in E_pen."""
    obj, geo = ball
    p = ((torch.rand(500, 3, generator=torch.Generator().manual_seed(0)) - 0.5) * 0.08).requires_grad_(True)
    sdf, depth = geo.signed_distance_and_physics_depth(p)
    assert torch.equal(sdf, geo.signed_distance(p)) and torch.equal(depth, geo.physics_depth_grid.query(p))
    assert (sdf < 0).any() and (sdf > 0).any()
    (g_fused,) = torch.autograd.grad((sdf + 2 * depth).sum(), p)
    (g_apart,) = torch.autograd.grad((geo.signed_distance(p) + 2 * geo.physics_depth_grid.query(p)).sum(), p)
    assert torch.allclose(g_fused, g_apart, atol=1e-5)


def test_penetration_depth_equals_its_lookup_of_every_point(ball):
    """penetration_depth looks up only the points near the object; its naive twin looks up every
    point. Same values and same gradients, bit for bit, on points inside, near and far away."""
    obj, geo = ball
    gen = torch.Generator().manual_seed(0)
    far = (torch.rand(1, 3000, 3, generator=gen) - 0.5) * 0.3  # a 30 cm cube: most far away
    surface, normal = geo.surface_samples(1500, seed=1)
    near = surface + normal * (torch.rand(1500, 1, generator=gen) * 0.025 - 0.005)  # 5 mm in to 20 mm out
    i = torch.randint(0, geo.sdf.values.shape[0], (1500, 3), generator=gen)
    on_faces = geo.sdf.origin + i * geo.sdf.spacing  # grid nodes: on the faces of 8 cells at once
    on_faces[::2, 0] += 0.5 * geo.sdf.spacing  # and on cell faces and edges
    p = torch.cat([far, torch.stack([near, on_faces])[None].reshape(1, 3000, 3)]).requires_grad_(True)
    depth = geo.penetration_depth(p)
    sdf, parts = geo.signed_distance_and_physics_depth(p)
    naive = torch.maximum(torch.relu(-sdf), parts)
    assert torch.equal(depth, naive) and (depth > 0).any()
    cells = geo._penetrable_cells
    index = ((p.detach() - geo.sdf.origin) / geo.sdf.spacing).floor().long().clamp(0, cells.shape[0] - 1)
    assert (~cells[index[..., 0], index[..., 1], index[..., 2]]).float().mean() > 0.5  # skipped points exercised
    (g,) = torch.autograd.grad((depth ** 2).sum(), p)
    (g_naive,) = torch.autograd.grad((naive ** 2).sum(), p)
    assert torch.equal(g, g_naive) and g.abs().sum() > 0
    xyz = p.detach().permute(2, 0, 1).contiguous().requires_grad_(True)  # coordinate-major, as E_pen reads the surface
    by_axis = geo.penetration_depth_of_coordinates(xyz)
    assert torch.equal(by_axis, depth)
    (g_axis,) = torch.autograd.grad((by_axis ** 2).sum(), xyz)
    assert torch.equal(g_axis.permute(1, 2, 0), g)


def test_energy_terms_read_in_the_object_frame_equal_the_palm_frame_formulas(ball):
    """GraspEnergy.terms moves the hand's points straight into the object's frame; its naive
    twin moves them into the palm frame, then by the inverse object transform, and takes E_dist
    as the least squared distance to the target zone's points. Same terms, same gradients."""
    hand = load_hand("allegro")
    obj, geo = ball
    energy = GraspEnergy(hand, geo, whole_surface=True, touch=True, sliced_spen=True)
    gen = torch.Generator().manual_seed(6)
    q = hand.model.random_q(3, gen).requires_grad_(True)
    T_po = refined_pose(torch.eye(4)[None].repeat(3, 1, 1), torch.tensor([[0.0, 0.06, 0.08]] * 3),
                        torch.rand(3, 3, generator=gen))  # object in front of the palm, turned
    z = hand.handprint.zone
    targets = ContactTargets.from_lists([{10: torch.tensor([0.01, 0.0, 0.02]), 22: torch.tensor([-0.02, 0.0, 0.0])},
                                         {3: torch.tensor([0.0, 0.02, 0.0])}, {}])
    active = torch.zeros(3, 23, dtype=torch.bool)
    active[:, [3, 10, 22]] = True
    fast = energy.terms(q, T_po, targets, active, late=True)
    T = hand.model.link_transforms(q)
    R, t = T_po[:, :3, :3], T_po[:, None, :3, 3]
    H = hand.handprint.from_transforms(T, normals=False)  # palm frame
    d2 = torch.cdist(targets.points @ R.transpose(1, 2) + t, H).pow(2)
    own = torch.where(targets.zone[..., None] == z[None, None], d2, torch.full_like(d2, float("inf")))
    dist = torch.where(targets.mask, own.amin(-1), torch.zeros_like(targets.mask, dtype=d2.dtype)).sum(-1)
    pen = geo.penetration_depth((hand.surface.from_transforms(T, normals=False) - t) @ R).sum(-1)
    torch.testing.assert_close(fast["dist"], dist, atol=1e-7, rtol=1e-5)
    torch.testing.assert_close(fast["pen"], pen, atol=1e-6, rtol=1e-5)
    assert (dist[:2] > 0).all() and dist[2] == 0 and (pen > 0).any()  # the third row has no targets
    (g_fast,) = torch.autograd.grad((fast["dist"] + fast["pen"]).sum(), q, retain_graph=True)
    (g_naive,) = torch.autograd.grad((dist + pen).sum(), q)
    torch.testing.assert_close(g_fast, g_naive, atol=1e-4, rtol=1e-3)


def test_sliced_e_spen_sees_the_self_overlaps_pybullet_sees(ball):
    """E_spen between slice centres (the sliced_self_penetration option) is positive wherever
    PyBullet finds two Shadow links more than 2 mm into each other; one centroid per link (the
    paper's E_spen) misses a fifth of those configurations. Zero at the straight pose."""
    import pybullet as p

    from cotograsp_sdk.physics.protocol import PROTOCOLS
    from cotograsp_sdk.physics.simulate import HandSimulator

    hand = load_hand("shadow")
    far = torch.eye(4)[None]
    far[0, :3, 3] = torch.tensor([5.0, 0, 0])  # no object near: E_spen is all that differs
    _, geo = ball
    none = (ContactTargets.from_lists([{}]), torch.zeros(1, 23, dtype=torch.bool))
    sliced, paper = GraspEnergy(hand, geo, sliced_spen=True), GraspEnergy(hand, geo)
    assert sliced.terms(hand.model.pose("straight")[None], far, *none, late=True)["spen"][0] == 0
    sim = HandSimulator(hand)
    sim._setup(PROTOCOLS["cotograsp"])
    q_all = hand.model.random_q(120, torch.Generator().manual_seed(0))
    overlapping, missed_sliced, missed_paper = 0, 0, 0
    for q in q_all:
        sim._reset_joints(q.numpy())
        p.performCollisionDetection(physicsClientId=sim.client)
        depth = max([-cp[8] for cp in p.getContactPoints(sim.body, sim.body, physicsClientId=sim.client)] + [0.0])
        if depth > 0.002:
            overlapping += 1
            missed_sliced += bool(sliced.terms(q[None], far, *none, late=True)["spen"][0] == 0)
            missed_paper += bool(paper.terms(q[None], far, *none, late=True)["spen"][0] == 0)
    assert overlapping > 40
    assert missed_sliced <= 0.02 * overlapping < 0.1 * overlapping <= missed_paper
    sim.close()


def test_template_fallback_takes_the_templates_zones_only_where_no_draw_passes(monkeypatch):
    """template_fallback: a pose whose network draws all fail the label check tries the template
    zones projected onto the object once (recorded as contacts_from "template"); where draws
    pass, the grasps are the ones made without it."""
    from cotograsp_sdk.objects.sets import object_set
    from cotograsp_sdk.synthesis import pipeline
    from cotograsp_sdk.synthesis.options import SynthesisOptions

    hand = load_hand("allegro")
    obj = next(e for e in object_set("dev") if e.name == "toy_cylinder").load()
    plain = pipeline.GraspSynthesizer(hand).run(obj, "M12", num=1, seed=0)
    fallback = pipeline.GraspSynthesizer(hand, options=SynthesisOptions(template_fallback=True))
    same = fallback.run(obj, "M12", num=1, seed=0)
    assert same.stats.template_fallbacks == 0 and same.stats.label_passed > 0
    assert [g.joints for g in same.grasps] == [g.joints for g in plain.grasps]
    assert {g.contacts_from for g in same.grasps} == {"network"}

    # Every draw refused: without the fallback nothing is found, with it the template's zones are.
    monkeypatch.setattr(pipeline, "label_consistent", lambda zones, template: False)
    with pytest.raises(pipeline.NoGraspFound):
        pipeline.GraspSynthesizer(hand).run(obj, "M12", num=1, seed=0)
    result = fallback.run(obj, "M12", num=1, seed=0)
    s = result.stats
    assert result.grasps and s.label_passed == 0 and s.template_fallbacks == s.poses
    assert s.label_checks == s.poses * fallback.options.resample_budget
    for g in result.grasps:
        assert g.contacts_from == "template" and g.resamples == fallback.options.resample_budget
        assert g.checks.force_closure and set(g.predicted_zones) == set(hand.topology("M12").zones)


def test_the_optimisers_adam_moves_its_parameters_as_torch_adam_does_bit_for_bit():
    """synthesis/adam.py writes torch.optim.Adam's update out (its import costs 1.2 s per
    process); torch's own Adam is the oracle: the iterates must be equal, not close, since
    the grasps depend on the last bit."""
    from cotograsp_sdk.synthesis.adam import Adam

    gen = torch.Generator().manual_seed(3)
    start = [torch.randn(12, 16, generator=gen), torch.randn(12, 3, generator=gen)]
    lrs = [0.05, 0.002]

    def loss(ps):  # non-quadratic, so every step's gradient differs
        return sum((torch.sin(3 * p) * p ** 2).sum() for p in ps)

    ours = [p.clone().requires_grad_(True) for p in start]
    theirs = [p.clone().requires_grad_(True) for p in start]
    mine = Adam(ours, lrs)
    ref = torch.optim.Adam([{"params": [p], "lr": lr} for p, lr in zip(theirs, lrs)])
    for _ in range(40):
        mine.step(torch.autograd.grad(loss(ours), ours))
        ref.zero_grad()
        loss(theirs).backward()
        ref.step()
        for a, b in zip(ours, theirs):
            assert torch.equal(a, b)
    assert not torch.equal(ours[0], start[0])
    with pytest.raises(ValueError, match="2 parameters but 1 learning rates"):
        Adam(ours, lrs[:1])


def test_each_targets_nearest_own_zone_point_by_brute_force(ball):
    """_own_zone_nearest's flat search against its naive twin, a loop over targets and their
    zone's points: the same index (the lowest of equally near points, which duplicated points
    make), unreachable exactly where the zone has no points (a padded target's zone 0)."""
    hand = load_hand("allegro")
    energy = GraspEnergy(hand, ball[1])
    zone = hand.handprint.zone
    gen = torch.Generator().manual_seed(2)
    targets = ContactTargets.from_lists([{3: torch.zeros(3), 10: torch.ones(3) * 0.01, 22: torch.zeros(3)},
                                         {5: torch.zeros(3)}, {}])
    targets.points += 0.03 * torch.randn(targets.points.shape, generator=gen)
    H = 0.05 * torch.randn(3, len(zone), 3, generator=gen)
    H[:, 1::2] = H[:, 0::2][:, :H[:, 1::2].shape[1]]  # every odd point on top of the even one before it
    nearest, reachable = energy._own_zone_nearest(targets, H)
    for b in range(3):
        for k in range(targets.zone.shape[1]):
            mine = torch.nonzero(zone == targets.zone[b, k])[:, 0]
            assert bool(reachable[b, k]) == (len(mine) > 0)
            if len(mine):
                d2 = ((H[b, mine] - targets.points[b, k]) ** 2).sum(-1)
                assert nearest[b, k] == mine[int(torch.nonzero(d2 == d2.min())[0, 0])]
    assert reachable[:2].sum() == 4 and not reachable[2].any()
